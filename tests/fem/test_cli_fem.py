"""The contact and calibrate commands."""

import json

import pytest

from multiscale.calibration import Calibration
from multiscale.cli import main


def test_contact_json(capsys, tmp_path, monkeypatch, mesh_dir):
    monkeypatch.setenv("MULTISCALE_MESH_DIR", str(mesh_dir))
    status = main(["contact", "--case", "disk-plates", "--forces", "5,20,50", "--json",
                   "--out", str(tmp_path / "out")])
    assert status == 0
    rows = json.loads(capsys.readouterr().out)
    assert [r["force_N"] for r in rows] == [5.0, 20.0, 50.0]
    for r in rows:
        assert {"force_N", "approach_mm", "half_width_mm", "peak_pressure_mpa",
                "newton_iterations"} <= set(r)
        assert r["half_width_mm"] == pytest.approx(r["hertz_half_width_mm"], rel=0.03)
    for name in ("disk-plates.csv", "disk-plates.png", "disk-plates.pvd", "disk-plates_000.vtu"):
        assert (tmp_path / "out" / name).exists()


@pytest.mark.parametrize("argv, match", [
    (["--diameter", "-3"], "diameter"),
    (["--diameter", "nan"], "finite"),
    (["--poisson", "0.5"], "0.5"),
    (["--forces", "1,x"], "--forces"),
    (["--forces", "-1"], "--forces"),
    (["--youngs", "0"], "Young"),
])
def test_contact_bad_input_exits_2_with_one_line(argv, match, capsys):
    assert main(["contact", *argv]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("multiscale: error:") and match in err and "\n" not in err


def test_calibrate_writes_a_fem_record(tmp_path, capsys, monkeypatch, mesh_dir):
    monkeypatch.setenv("MULTISCALE_MESH_DIR", str(mesh_dir))
    config = tmp_path / "c.toml"
    config.write_text("n_forces = 4\n")
    out = tmp_path / "calibration.json"
    assert main(["calibrate", "--config", str(config), "--out", str(out)]) == 0
    record = Calibration.from_json(out)
    assert record.source == "fem"
    assert "k_pp" in capsys.readouterr().out
    assert (tmp_path / "calibration_linear_spring.png").exists()
