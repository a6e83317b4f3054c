"""Output paths: refused before any work, written with a fallback, one run per directory."""

import errno
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

from multiscale.cli import main
from multiscale.io.json import write_json_atomic
from multiscale.io.paths import (
    OutputError,
    check_output_dir,
    check_output_file,
    check_stdout,
    output_lock,
    save_or_fallback,
)

ROOT = Path(__file__).resolve().parents[1]
PACKING = ROOT / "tests" / "dem" / "data" / "n7_packing.json"
IS_ROOT = hasattr(os, "geteuid") and os.geteuid() == 0


def _cli(*argv, timeout=120, **kwargs):
    """``python -m multiscale ARGV`` from the repository root (the checkout's package)."""
    return subprocess.run([sys.executable, "-m", "multiscale", *argv], capture_output=True,
                          text=True, cwd=ROOT, timeout=timeout, **kwargs)


def _one_line_error(proc, *needles):
    assert proc.returncode == 2, proc.stderr
    assert proc.stderr.count("\n") == 1 and proc.stderr.startswith("multiscale: error:"), \
        proc.stderr
    assert "Traceback" not in proc.stderr
    for needle in needles:
        assert needle in proc.stderr, proc.stderr


# ------------------------------------------------------------------ the checks
@pytest.mark.parametrize("check", [check_output_dir, check_output_file])
@pytest.mark.parametrize("path, root", [("/proc/results", "/proc"), ("/sys/x/y", "/sys"),
                                        ("/dev/out", "/dev")])
def test_virtual_file_systems_are_refused(check, path, root):
    with pytest.raises(OutputError, match=f"under {root}"):
        check(path, "--out")


def test_a_new_directory_is_accepted_and_not_created(tmp_path):
    target = tmp_path / "a" / "b" / "c"
    assert check_output_dir(target) == target
    assert not (tmp_path / "a").exists()
    assert check_output_dir(tmp_path) == tmp_path
    assert list(tmp_path.iterdir()) == []  # the write probe left nothing
    if Path("/dev/shm").is_dir():  # a real file system under /dev
        check_output_dir("/dev/shm/multiscale-results")


def test_a_file_where_a_directory_is_needed(tmp_path):
    f = tmp_path / "f.json"
    f.write_text("{}")
    with pytest.raises(OutputError, match="is a file, but a directory is needed"):
        check_output_dir(f)
    with pytest.raises(OutputError, match="is a file, not a directory"):
        check_output_dir(f / "sub")
    with pytest.raises(OutputError, match="is a file, not a directory"):
        check_output_file(f / "ramp.json")


def test_a_directory_or_a_fifo_where_a_file_is_needed(tmp_path):
    with pytest.raises(OutputError, match="is a directory, but a file is needed"):
        check_output_file(tmp_path)
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    with pytest.raises(OutputError, match="not a regular file"):
        check_output_file(fifo)
    existing = tmp_path / "old.json"
    existing.write_text("{}")
    assert check_output_file(existing) == existing
    assert check_output_file(tmp_path / "new" / "r.json") == tmp_path / "new" / "r.json"


@pytest.mark.skipif(IS_ROOT, reason="root writes into read-only directories")
def test_an_unwritable_parent(tmp_path):
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o500)
    try:
        with pytest.raises(OutputError, match="not writable"):
            check_output_dir(locked / "out")
        with pytest.raises(OutputError, match="not writable"):
            check_output_file(locked / "r.json")
    finally:
        locked.chmod(0o700)


def test_stdout_to_dev_full_is_refused(tmp_path):
    with open("/dev/full", "w") as full, pytest.raises(OutputError, match="/dev/full"):
        check_stdout(full)
    with open(tmp_path / "out.txt", "w") as regular:
        check_stdout(regular)


# ------------------------------------------------------------ fallback and lock
def test_a_failed_write_keeps_the_result_next_to_the_target(tmp_path):
    target = tmp_path / "ramp.json"
    target.mkdir()  # appeared after the check: the rename onto it fails
    data = {"steps": [1, 2, 3]}
    with pytest.raises(OutputError) as info:
        save_or_fallback(target, lambda p: write_json_atomic(p, data), "the ramp")
    message = str(info.value)
    kept = tmp_path / f"ramp-unsaved-{os.getpid()}.json"
    assert str(target) in message and str(kept) in message
    assert json.loads(kept.read_text()) == data


def test_no_fallback_at_all_says_nothing_was_saved(tmp_path):
    def never(path):
        raise OSError(errno.ENOSPC, "No space left on device", str(path))

    with pytest.raises(OutputError, match="nothing was saved"):
        save_or_fallback(tmp_path / "r.json", never, "the ramp")


def test_a_second_holder_of_the_lock_is_refused_and_the_lock_dies_with_it(tmp_path):
    with output_lock(tmp_path, "enumeration"):
        with pytest.raises(OutputError, match=rf"another enumeration \(process {os.getpid()}\)"):
            with output_lock(tmp_path, "enumeration"):
                pass
        holder = subprocess.run(
            [sys.executable, "-c", "import sys; from multiscale.io.paths import output_lock\n"
             "try:\n  with output_lock(sys.argv[1]): pass\nexcept Exception as e: print(e)",
             str(tmp_path)], capture_output=True, text=True, cwd=ROOT)
        assert "another run" in holder.stdout
    with output_lock(tmp_path):  # released
        pass


# ------------------------------------------------------ every command, upfront
WRITERS = [
    ("bulk", ["bulk", "--fill", f"{PACKING}:0"], "file"),
    ("shear", ["shear", "--fill", f"{PACKING}:0"], "file"),
    ("calibrate", ["calibrate"], "file"),
    ("show", ["show", str(ROOT / "studies" / "packings" / "N7")], "png"),
    ("enumerate", ["enumerate", "--particles", "3", "--trials", "20"], "dir"),
    ("run", ["run", "--quick", "--frictionless", "--fill", f"{PACKING}:0"], "dir"),
    ("study", ["study", "studies/bulk.toml"], "dir"),
    ("contact", ["contact"], "dir"),
    ("export", ["export"], "dir"),
]


def _out(kind, path):
    return ["--png", str(path)] if kind == "png" else ["--out", str(path)]


@pytest.mark.parametrize("name, argv, kind", WRITERS, ids=[w[0] for w in WRITERS])
def test_every_command_refuses_an_unwritable_out_before_any_work(tmp_path, name, argv, kind):
    t0 = time.perf_counter()
    proc = _cli(*argv, *_out(kind, "/proc/multiscale-out" + (".json" if kind == "file" else "")))
    _one_line_error(proc, "/proc", "virtual file system")
    wrong = tmp_path / "wrong"
    if kind == "dir":
        wrong.write_text("a file")
        _one_line_error(_cli(*argv, *_out(kind, wrong)), str(wrong), "directory is needed")
    else:
        wrong.mkdir()
        _one_line_error(_cli(*argv, *_out(kind, wrong)), str(wrong), "file is needed")
    # refused before the work: well under the seconds to minutes each command computes
    assert time.perf_counter() - t0 < 30


def test_stdout_to_dev_full_and_a_closed_pipe():
    with open("/dev/full", "w") as full:
        proc = subprocess.run([sys.executable, "-m", "multiscale", "geometry"], stdout=full,
                              stderr=subprocess.PIPE, text=True, cwd=ROOT)
    _one_line_error(proc, "/dev/full")
    closed = subprocess.Popen([sys.executable, "-m", "multiscale", "geometry", "--json"],
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, cwd=ROOT)
    closed.stdout.close()  # the reader is gone before the first line
    _, err = closed.communicate(timeout=60)
    assert closed.returncode == 0 and err == b""


def test_stdout_that_fails_later_is_one_line(capsys, monkeypatch):
    class Full:
        def write(self, text):
            raise OSError(errno.ENOSPC, "No space left on device")

        def flush(self):
            pass

    monkeypatch.setattr(sys, "stdout", Full())
    assert main(["geometry"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "No space left on device" in err


# ------------------------------------------- what was computed is never lost
def _fail_on(monkeypatch, cls, target):
    real = cls.to_json

    def to_json(self, path):
        if Path(path) == target:
            raise OSError(errno.ENOSPC, "No space left on device", str(path))
        return real(self, path)

    monkeypatch.setattr(cls, "to_json", to_json)


def test_bulk_keeps_its_ramp_when_the_write_fails(tmp_path, monkeypatch, capsys):
    from multiscale.ring.loads import Ramp

    target = tmp_path / "ramp.json"
    _fail_on(monkeypatch, Ramp, target)
    monkeypatch.chdir(tmp_path)
    assert main(["bulk", "--quiet", "--fill", f"{PACKING}:0", "--steps", "2", "--out",
                 str(target)]) == 2
    err = capsys.readouterr().err
    kept = tmp_path / f"ramp-unsaved-{os.getpid()}.json"
    assert err.count("\n") == 1 and str(kept) in err and "No space left" in err
    ramp = Ramp.from_json(kept)
    assert ramp.kind == "bulk" and len(ramp.steps) == 5  # 2 up, 2 down and the start


def test_calibrate_keeps_its_record_when_the_write_fails(tmp_path, monkeypatch, capsys):
    from multiscale.calibration import Calibration

    monkeypatch.setenv("MULTISCALE_MESH_DIR", str(ROOT / "meshes"))
    config = tmp_path / "c.toml"
    config.write_text("n_forces = 4\n")
    target = tmp_path / "calibration.json"
    _fail_on(monkeypatch, Calibration, target)
    assert main(["calibrate", "--config", str(config), "--out", str(target)]) == 2
    err = capsys.readouterr().err
    kept = tmp_path / f"calibration-unsaved-{os.getpid()}.json"
    assert err.count("\n") == 1 and str(kept) in err
    record = Calibration.from_json(kept)
    assert record.source == "fem" and record.k_pp_n_per_mm > 0
