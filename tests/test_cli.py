"""The command line: JSON output, errors as one line with exit status 2."""

import json
import subprocess
import sys

import pytest

from multiscale.cli import main


def test_geometry_json_has_the_documented_keys(capsys):
    assert main(["geometry", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["n_nodes"] == 64 and data["n_bonds"] == 80
    assert data["zero_modes"] == 48 and data["nontrivial_zero_modes"] == 45
    assert data["cell_free_area_mm2"] == pytest.approx(2084.0, abs=5.0)
    assert data["largest_disk_mm"] == pytest.approx(45.0, abs=0.1)
    phis = data["single_disk_packing_fractions"]
    assert [round(phis[k], 3) for k in ("44", "44.5", "45")] == [0.730, 0.746, 0.763]


def test_geometry_reads_a_config(tmp_path, capsys):
    cfg = tmp_path / "ring.toml"
    cfg.write_text("n_cells = 12\nouter_segments = 2\nhinge_length = 1.0\n")
    assert main(["geometry", "--config", str(cfg), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["n_nodes"] == 36 and data["zero_modes"] == 24
    assert data["parameters"]["n_cells"] == 12


def test_human_table(capsys):
    assert main(["geometry"]) == 0
    out = capsys.readouterr().out
    assert "zero modes" in out and "45 non-trivial" in out


@pytest.mark.parametrize(
    "content, match",
    [
        ("inner_radius = -3.0\n", "inner_radius"),
        ("n_cells = 2\n", "n_cells"),
        ("wall_thicknes = 1.0\n", "unknown ring parameter"),
        ("inner_radius = [\n", "not valid TOML"),
        ("inner_radius = 'big'\n", "real number"),
        ("wall_thickness = 60.0\nhinge_length = 1.0\n", "too thick"),
    ],
)
def test_bad_config_exits_2_with_one_line(tmp_path, capsys, content, match):
    cfg = tmp_path / "bad.toml"
    cfg.write_text(content)
    assert main(["geometry", "--config", str(cfg)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("multiscale: error:")
    assert match in err and str(cfg) in err


def test_missing_config(capsys, tmp_path):
    assert main(["geometry", "--config", str(tmp_path / "nope.toml")]) == 2
    assert "does not exist" in capsys.readouterr().err


def test_installed_command_error_path_and_debug(tmp_path):
    cfg = tmp_path / "bad.toml"
    cfg.write_text("outer_radius = nan\n")
    cmd = [sys.executable, "-m", "multiscale", "geometry", "--config", str(cfg)]
    plain = subprocess.run(cmd, capture_output=True, text=True)
    assert plain.returncode == 2
    assert plain.stderr.count("\n") == 1 and "Traceback" not in plain.stderr
    debug = subprocess.run([*cmd, "--debug"], capture_output=True, text=True)
    assert debug.returncode != 0 and "Traceback" in debug.stderr and "GeometryError" in debug.stderr


def test_every_subcommand_has_help(capsys):
    for command in ("geometry", "run"):
        with pytest.raises(SystemExit) as info:
            main([command, "--help"])
        assert info.value.code == 0
    assert "usage" in capsys.readouterr().out


def test_run_prints_the_summary(capsys, tmp_path):
    from pathlib import Path

    packing = Path(__file__).parent / "dem" / "data" / "n7_packing.json"
    out = tmp_path / "run"
    # frictionless: the quick main job in seconds (the frictional ring: tests/ring, studies)
    assert main(["run", "--quick", "--frictionless", "--fill", f"{packing}:0", "--out",
                 str(out), "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)["configurations"]["7 particles"]
    assert len(rows) == 2
    assert set(rows[0]) >= {"pressure_over_E", "B_over_E", "G_over_E", "G_over_B"}
    assert (out / "summary.md").exists() and (out / "g_over_b.png").exists()


# ------------------------------------------------------------- global flags
ROOT = __import__("pathlib").Path(__file__).resolve().parents[1]
PACKING = ROOT / "tests" / "dem" / "data" / "n7_packing.json"


class _Stderr:
    def __init__(self, tty):
        self.tty = tty

    def isatty(self):
        return self.tty


@pytest.mark.parametrize("argv, tty, progress, quiet", [
    (["geometry"], False, False, False),
    (["geometry"], True, True, False),              # on by default on a terminal
    (["geometry", "--progress"], False, True, False),
    (["--progress", "geometry"], False, True, False),
    (["geometry", "--no-progress"], True, False, False),
    (["--quiet", "geometry"], True, False, True),
    (["geometry", "-q", "--progress"], True, False, True),
    (["run", "--progress"], False, True, False),    # a command that defines --progress itself
    (["study", "s.toml", "--out", "o", "--no-progress"], True, False, False),
    (["enumerate", "--particles", "3", "--out", "o"], True, True, False),
])
def test_global_progress_flags_resolve_for_every_command(argv, tty, progress, quiet):
    from multiscale.cli import build_parser, resolve_global_flags

    args = build_parser().parse_args(argv)
    resolve_global_flags(args, stderr=_Stderr(tty))
    assert args.progress is progress and args.quiet is quiet


def test_progress_flags_have_help_in_every_command(capsys):
    for command in ("run", "study", "calibrate", "contact", "enumerate", "bulk"):
        with pytest.raises(SystemExit):
            main([command, "--help"])
        out = capsys.readouterr().out
        assert "--no-progress" in out and "--quiet" in out
        assert "show progress bars (the default when stderr is a terminal)" in " ".join(
            out.split())


def test_progress_bar_follows_args_progress():
    from argparse import Namespace

    from multiscale.commands._common import format_duration, progress_bar

    assert progress_bar(Namespace(progress=False), total=3).disable
    assert not progress_bar(Namespace(progress=True), total=3).disable
    assert format_duration(0.2) == "under a second"
    assert format_duration(40) == "about 40 s"
    assert format_duration(200) == "about 3.3 min"
    assert format_duration(3 * 3600) == "about 3 h"


def test_start_message_says_what_runs_and_quiet_silences_it(capsys):
    argv = ["bulk", "--fill", f"{PACKING}:0", "--steps", "1", "--no-unload"]
    assert main(argv) == 0
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert err.startswith("multiscale bulk: 1 cord load steps to 0.07 MPa, 112 disks; ")
    assert "second" in err or "about" in err
    assert main([*argv, "--quiet"]) == 0
    assert capsys.readouterr().err == ""


# ------------------------------------------------- messages that name the fix
def _cli(*argv):
    return subprocess.run([sys.executable, "-m", "multiscale", *argv], capture_output=True,
                          text=True, cwd=ROOT, timeout=120)


@pytest.mark.parametrize("argv, expected", [
    (["bulk", "--k-pp", "-1"], "--k-pp must be > 0 N/mm, got -1.0"),
    (["shear", "--k-pb", "0"], "--k-pb must be > 0 N/mm, got 0.0"),
    (["bulk", "--k-theta", "-1"], "--k-theta must be >= 0 N mm/rad"),
    (["bulk", "--max-pressure", "-1"], "--max-pressure must be > 0 MPa, got -1.0"),
    (["bulk", "--max-pressure", "0"], "--max-pressure must be > 0 MPa, got 0.0"),
    (["shear", "--pressure", "-0.01"], "--pressure must be > 0 MPa"),
    (["shear", "--window", "10", "2"], "--window 10 2 is reversed or empty"),
    (["shear", "--window", "5", "5"], "--window 5 5 is reversed or empty"),
    (["shear", "--window", "50", "60"], "--window 50 60 N holds 0 of the loading forces"),
    (["shear", "--window", "2.1", "2.9"], "--window 2.1 2.9 N holds 0 of the loading forces"),
    (["bulk", "--fill", f"{PACKING}:-1"], "there is no packing -1"),
    (["bulk", "--fill", f"{PACKING}:x"], "the packing index 'x' is not an integer"),
])
def test_bad_options_are_refused_upfront_in_one_line_naming_the_fix(argv, expected):
    proc = _cli(*argv)
    assert proc.returncode == 2
    assert proc.stderr.count("\n") == 1 and proc.stderr.startswith("multiscale: error:")
    assert expected in proc.stderr
    assert "0.0 MPa and" not in proc.stderr and "positive length" not in proc.stderr


def test_a_window_with_two_loading_forces_is_accepted():
    from multiscale.commands.shear import check_window
    from multiscale.errors import ParameterError

    check_window(2.0, 3.0, 12.0, 12)  # forces 2 and 3 N
    with pytest.raises(ParameterError, match="holds 1 of"):
        check_window(2.0, 2.5, 12.0, 12)
