"""Enumeration: uniqueness up to symmetry and relabelling, determinism, resume."""

import json
import os
import signal
import subprocess
import sys
import time
from dataclasses import replace

import numpy as np
import pytest

from multiscale import ConfigError
from multiscale.cli import main
from multiscale.dem.enumerate import EnumerationSpec, enumerate_packings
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
           "--out", str(out)]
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
