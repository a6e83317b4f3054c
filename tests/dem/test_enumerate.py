"""Enumeration: uniqueness up to symmetry and relabelling, determinism, resume."""

import itertools
import json
import math
import os
import signal
import subprocess
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from multiscale import ConfigError, ParameterError
from multiscale.cli import main
from multiscale.dem.enumerate import (
    EnumerationSpec,
    check_memory,
    enumerate_packings,
    max_disks,
    run_chunk,
)
from multiscale.dem.jamming import jam, trial_seed
from multiscale.dem.packing import read_packings
from multiscale.dem.unique import UniquePackings, same_configuration
from multiscale.geometry import Cell, ConvexPolygon, Ring
from multiscale.geometry.symmetry import polygon_symmetries
from multiscale.parallel import ProcessExecutor, SerialExecutor

CELL = Ring().cell
SYMMETRIES = polygon_symmetries(CELL.centerline)


def test_ring_cell_has_a_mirror_and_squares_have_eight_symmetries():
    assert len(SYMMETRIES) == 2 and SYMMETRIES[1].is_reflection
    mirrored = SYMMETRIES[1].apply(CELL.centerline.vertices)
    expected = CELL.centerline.vertices[SYMMETRIES[1].vertex_map]
    np.testing.assert_allclose(mirrored, expected, atol=1e-9)
    square = ConvexPolygon.from_vertices([[0, 0], [2, 0], [2, 2], [0, 2]])
    assert len(polygon_symmetries(square)) == 8
    assert len(polygon_symmetries(ConvexPolygon.from_vertices([[0, 0], [3, 0], [1, 2]]))) == 1


def _mirrored_and_relabelled(packing, perm):
    sym = SYMMETRIES[1]
    inverse = np.argsort(perm)
    return replace(
        packing,
        positions_mm=sym.apply(packing.positions_mm)[perm],
        radii_mm=packing.radii_mm[perm],
        pp_contacts=inverse[packing.pp_contacts],
        pw_contacts=np.stack([inverse[packing.pw_contacts[:, 0]],
                              sym.edge_map[packing.pw_contacts[:, 1]]], axis=1),
        rattlers=np.sort(inverse[packing.rattlers]),
    )


def test_a_mirrored_relabelled_packing_counts_once_and_a_different_one_twice():
    a = jam(CELL, 6, seed=trial_seed(0, 1)).to_packing()
    perm = np.random.default_rng(0).permutation(6)
    b = _mirrored_and_relabelled(a, perm)
    assert not np.allclose(a.positions_mm, b.positions_mm)
    assert same_configuration(a, b, SYMMETRIES)
    assert not same_configuration(a, b, SYMMETRIES[:1])  # not without the mirror
    # a different packing with the same phi (same disks): the first one shifted
    c = replace(a, positions_mm=a.positions_mm + [0.5, 0.0])
    assert c.phi == a.phi
    u = UniquePackings(SYMMETRIES)
    for p in (a, b, c):
        u.add(p)
    assert len(u) == 2 and u.counts == [2, 1]


SMALL = EnumerationSpec(CELL, 4, trials=60, seed=3, chunk_size=10)


def _packings(path):
    return [(round(p.phi, 12), p.count, p.first_trial) for p in read_packings(path)]


def test_one_or_two_workers_give_the_same_packings(tmp_path):
    r1 = enumerate_packings(SMALL, tmp_path / "one", SerialExecutor())
    pool = ProcessExecutor(2)
    try:
        r2 = enumerate_packings(SMALL, tmp_path / "two", pool)
    finally:
        pool.close()
    a = _packings(tmp_path / "one" / "packings.json")
    assert a == _packings(tmp_path / "two" / "packings.json")
    assert sum(c for _, c, _ in a) + r1.summary["failed"] == SMALL.trials
    assert r1.summary["unique"] == r2.summary["unique"] == len(a)
    s = json.loads((tmp_path / "one" / "summary.json").read_text())
    for key in ("particles", "trials", "unique", "seconds", "packings_per_second", "seed",
                "failed"):
        assert key in s
    assert a == sorted(a, key=lambda t: -t[0])  # densest first


def test_dask_engine_gives_the_same_packings(tmp_path):
    distributed = pytest.importorskip("distributed")
    from multiscale.parallel import DaskExecutor

    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        ex = DaskExecutor(cluster.scheduler_address)
        try:
            enumerate_packings(SMALL, tmp_path / "dask", ex)
        finally:
            ex.close()
    enumerate_packings(SMALL, tmp_path / "serial", SerialExecutor())
    assert _packings(tmp_path / "dask" / "packings.json") == \
        _packings(tmp_path / "serial" / "packings.json")


def test_killed_and_resumed_run_gives_the_same_packings(tmp_path):
    out = tmp_path / "killed"
    cmd = [sys.executable, "-m", "multiscale", "enumerate", "--particles", "4", "--trials",
           "400", "--seed", "9", "--workers", "1", "--chunk-size", "10", "--no-progress",
           "--quiet", "--out", str(out)]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    chunks = out / "chunks"
    deadline = time.time() + 120
    while time.time() < deadline and len(list(chunks.glob("chunk_*.json"))) < 2:
        time.sleep(0.05)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    assert not (out / "packings.json").exists()  # it really was interrupted
    done_before = len(list(chunks.glob("chunk_*.json")))
    assert done_before >= 2
    subprocess.run(cmd, check=True, capture_output=True)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["resumed_trials"] > 0
    ref = tmp_path / "ref"
    subprocess.run([*cmd[:-1], str(ref)], check=True, capture_output=True)
    assert _packings(out / "packings.json") == _packings(ref / "packings.json")


def test_a_different_run_in_the_same_directory_is_refused(tmp_path):
    enumerate_packings(SMALL, tmp_path, SerialExecutor())
    with pytest.raises(ConfigError, match="different enumeration"):
        enumerate_packings(replace(SMALL, seed=4), tmp_path, SerialExecutor())


def test_cli_enumerate_and_show(tmp_path, capsys):
    out = tmp_path / "e"
    assert main(["enumerate", "--particles", "3", "--trials", "20", "--workers", "1",
                 "--no-progress", "--out", str(out), "--json", "--plot"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["particles"] == 3 and summary["trials"] == 20
    data = json.loads((out / "packings.json").read_text())
    for key in ("phi", "count", "radius_mm", "positions_mm", "contacts", "rattlers"):
        assert key in data[0]
    assert (out / "gallery.png").stat().st_size > 1000
    assert main(["show", str(out), "--png", str(tmp_path / "g.png")]) == 0
    assert (tmp_path / "g.png").exists()


def test_cli_bad_cell_file(tmp_path, capsys):
    bad = tmp_path / "c.toml"
    bad.write_text("vertices = [[0, 0], [4, 0], [1, 1], [4, 4], [0, 4]]\n")
    assert main(["enumerate", "--particles", "3", "--cell", str(bad), "--out",
                 str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "not convex" in err and err.count("\n") == 1


def test_user_cell_file_and_spec_round_trip(tmp_path):
    cell = Cell.from_vertices([[0, 0], [30, 0], [30, 20], [0, 20]], 0.5)
    spec = EnumerationSpec(cell, 3, trials=5, seed=1, radius_ratios=(1.0, 1.2, 0.8))
    back = EnumerationSpec.from_dict(json.loads(json.dumps(spec.to_dict())))
    assert back.to_dict() == spec.to_dict()


@pytest.mark.parametrize("args, match", [
    (["--particles", "0"], "particles"),
    (["--particles", "3", "--trials", "-5"], "trials"),
    (["--particles", "3", "--workers", "0"], "workers"),
    (["--particles", "3", "--radius-ratios", "1,x,2"], "comma-separated"),
    (["--particles", "3", "--radius-ratios", "1,2"], "one per particle"),
])
def test_cli_enumerate_bad_input_is_one_line(tmp_path, capsys, args, match):
    assert main(["enumerate", *args, "--out", str(tmp_path / "o"), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert match in err and err.count("\n") == 1


# --------------------------------------------------------------- upfront limits
ROOT = Path(__file__).resolve().parents[2]


def _cli(*argv, **kwargs):
    return subprocess.run([sys.executable, "-m", "multiscale", *argv], capture_output=True,
                          text=True, cwd=ROOT, timeout=120, **kwargs)


def _one_line_error(proc, *needles):
    assert proc.returncode == 2, proc.stderr
    assert proc.stderr.count("\n") == 1 and proc.stderr.startswith("multiscale: error:")
    for needle in needles:
        assert needle in proc.stderr, proc.stderr


def test_the_largest_n_is_the_densest_packing_of_1_mm_disks():
    expected = math.floor(math.pi / (2 * math.sqrt(3)) * CELL.free_area / (math.pi / 4))
    assert max_disks(CELL) == expected == 2406
    # polydisperse: the smallest disk is 1 mm, the others larger in proportion
    assert max_disks(CELL, (1.0, 2.0)) == math.floor(0.9068996821171089 * CELL.free_area
                                                     / (math.pi / 4 * 2.5))
    EnumerationSpec(CELL, 2406, trials=1)
    with pytest.raises(ParameterError, match="at most 2406 disks"):
        EnumerationSpec(CELL, 2407, trials=1)


def test_too_many_particles_are_refused_at_once_and_nothing_is_written(tmp_path):
    out = tmp_path / "e"
    t0 = time.perf_counter()
    proc = _cli("enumerate", "--particles", "100000", "--out", str(out))
    _one_line_error(proc, "--particles 100000 cannot fit the cell", "2406",
                    "0.9069", "1 mm")
    assert time.perf_counter() - t0 < 20 and not out.exists()


def test_memory_bound_names_the_memory_and_the_fix():
    check_memory(2000, workers=2, total_bytes=64 * 2000**2 * 4)  # half the memory: fits
    with pytest.raises(ParameterError, match=r"--particles 1000 or fewer, or fewer --workers"):
        check_memory(2000, workers=2, total_bytes=64 * 2000**2)


def test_trials_are_streamed_lazily_with_a_bounded_number_in_flight():
    huge = EnumerationSpec(CELL, 3, trials=10**12, chunk_size=200)
    chunks = huge.chunks()
    assert next(chunks) == (0, 200) and next(chunks) == (200, 400)  # no list of 5e9 chunks
    pool = ProcessExecutor(2)
    submitted = []

    def tasks():
        for i in itertools.count():
            submitted.append(i)
            yield (i,)

    try:
        results = pool.map_unordered(abs, tasks())
        got = [next(results) for _ in range(10)]
        assert sorted(r for _, r in got) == sorted(i for i, _ in got)
        assert len(submitted) <= 10 + 2 * pool.workers  # drawn only as results come back
    finally:
        pool.close()


def test_streamed_runs_give_the_packings_of_chunked_trials(tmp_path):
    """A run over a lazy chunk stream equals the union of its chunks run one by one."""
    spec = EnumerationSpec(CELL, 3, trials=30, seed=5, chunk_size=7)
    result = enumerate_packings(spec, tmp_path / "e", SerialExecutor())
    assert list(spec.chunks())[-1] == (28, 30)
    counted = sum(sum(d["count"] for d in run_chunk(spec.to_dict(), s, e)["packings"])
                  for s, e in spec.chunks())
    assert counted == result.summary["valid"] == sum(p.count for p in result.packings)


# ----------------------------------------------------------------------- faults
def _children(pid):
    kids = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                status = (entry / "status").read_text()
            except OSError:
                continue
            fields = dict(line.split(":", 1) for line in status.splitlines() if ":" in line)
            if int(fields["PPid"]) == pid:
                kids.append(int(entry.name))
    return kids


def _running(pid):
    try:
        state = Path(f"/proc/{pid}/status").read_text().split("State:")[1].split()[0]
    except (OSError, IndexError):
        return False
    return state not in ("Z", "X")  # a zombie has stopped computing


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_sigkill_of_the_main_process_leaves_no_worker_alive(tmp_path):
    proc = subprocess.Popen([sys.executable, "-m", "multiscale", "enumerate", "--particles",
                             "4", "--trials", "100000", "--workers", "2", "--quiet", "--out",
                             str(tmp_path / "e")], cwd=ROOT, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    deadline = time.time() + 60
    workers = []
    while time.time() < deadline and len(workers) < 2:
        time.sleep(0.1)
        workers = _children(proc.pid)
    assert len(workers) == 2, "the workers never started"
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    deadline = time.time() + 5
    while time.time() < deadline and any(_running(w) for w in workers):
        time.sleep(0.1)
    alive = [w for w in workers if _running(w)]
    for w in alive:  # do not leave them behind even when the test fails
        os.kill(w, signal.SIGKILL)
    assert alive == []


def test_a_second_run_into_a_locked_directory_is_refused(tmp_path):
    from multiscale.io.paths import output_lock

    out = tmp_path / "e"
    out.mkdir()
    argv = ("enumerate", "--particles", "3", "--trials", "20", "--workers", "1", "--out",
            str(out))
    with output_lock(out, "enumeration"):
        proc = _cli(*argv)
    _one_line_error(proc, f"another enumeration (process {os.getpid()})", "wait for it")
    assert not (out / "run.json").exists()
    assert _cli(*argv).returncode == 0  # once the first is done


def test_a_failed_validation_leaves_nothing_behind(tmp_path):
    out = tmp_path / "e"
    argv = ["enumerate", "--particles", "3", "--trials", "20", "--workers", "1", "--out",
            str(out)]
    _one_line_error(_cli(*argv, "--radius-ratios", "1,-1,1"), "finite and > 0")
    assert not out.exists()
    assert _cli(*argv, "--radius-ratios", "1,1.2,1").returncode == 0


class _Broken(SerialExecutor):
    def map_unordered(self, fn, tasks):
        raise RuntimeError("the cluster went away")
        yield  # pragma: no cover


def test_a_run_that_fails_before_its_first_chunk_removes_what_it_made(tmp_path):
    fresh = tmp_path / "fresh"
    with pytest.raises(RuntimeError):
        enumerate_packings(SMALL, fresh, _Broken())
    assert not fresh.exists()
    existing = tmp_path / "existing"
    existing.mkdir()
    (existing / "notes.txt").write_text("mine")
    with pytest.raises(RuntimeError):
        enumerate_packings(SMALL, existing, _Broken())
    assert sorted(p.name for p in existing.iterdir()) == ["notes.txt"]
    enumerate_packings(SMALL, existing, SerialExecutor())  # the same command now runs


def test_fewer_trials_than_a_finished_run_are_refused(tmp_path):
    enumerate_packings(SMALL, tmp_path, SerialExecutor())
    with pytest.raises(ConfigError, match="holds an enumeration of 60 trials; give --trials 60"):
        enumerate_packings(replace(SMALL, trials=30), tmp_path, SerialExecutor())


def _chunk_bytes(out):
    return {p.name: p.read_bytes() for p in sorted((out / "chunks").glob("chunk_*.json"))}


def test_more_trials_extend_a_finished_run_from_the_command_line(tmp_path):
    out = tmp_path / "e"
    argv = ["enumerate", "--particles", "3", "--seed", "2", "--workers", "1", "--chunk-size",
            "10", "--quiet", "--json", "--out", str(out)]
    assert _cli(*argv, "--trials", "30").returncode == 0
    first = _chunk_bytes(out)
    proc = _cli(*argv, "--trials", "60")
    assert proc.returncode == 0, proc.stderr
    summary = json.loads(proc.stdout)
    assert summary["trials"] == 60 and summary["resumed_trials"] == 30
    assert summary["trials_this_run"] == 30
    assert json.loads((out / "run.json").read_text())["spec"]["trials"] == 60
    after = _chunk_bytes(out)
    assert {k: after[k] for k in first} == first  # the first trials are untouched
    ref = tmp_path / "ref"
    assert _cli(*argv[:-1], str(ref), "--trials", "60").returncode == 0
    assert (out / "packings.json").read_bytes() == (ref / "packings.json").read_bytes()


def test_extending_1000_trials_to_2000_gives_the_packings_of_a_fresh_2000(tmp_path):
    """The issue's case: 1000 -> 2000 trials of 3 disks (about 20 s on two workers)."""
    small = EnumerationSpec(CELL, 3, trials=1000, seed=11, chunk_size=150)  # last chunk partial
    pool = ProcessExecutor(2)
    try:
        enumerate_packings(small, tmp_path / "grown", pool)
        first = _chunk_bytes(tmp_path / "grown")
        grown = enumerate_packings(replace(small, trials=2000), tmp_path / "grown", pool)
        fresh = enumerate_packings(replace(small, trials=2000), tmp_path / "fresh", pool)
    finally:
        pool.close()
    assert grown.summary["resumed_trials"] == 900  # chunk 900-1050 was 900-1000: recomputed
    after = _chunk_bytes(tmp_path / "grown")
    assert {k: after[k] for k in first if k != "chunk_000000900.json"} == \
        {k: v for k, v in first.items() if k != "chunk_000000900.json"}
    a = json.loads((tmp_path / "grown" / "packings.json").read_text())
    b = json.loads((tmp_path / "fresh" / "packings.json").read_text())
    assert a == b and sum(p["count"] for p in a) + grown.summary["failed"] == 2000
    assert grown.summary["failed"] == fresh.summary["failed"]
