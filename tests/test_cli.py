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
    assert main(["run", "--quick", "--fill", f"{packing}:0", "--out", str(out), "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)["configurations"]["7 particles"]
    assert len(rows) == 2
    assert set(rows[0]) >= {"pressure_over_E", "B_over_E", "G_over_E", "G_over_B"}
    assert (out / "summary.md").exists() and (out / "g_over_b.png").exists()
