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
    from multiscale.geometry import Ring

    assert record.hinge == Ring().hinge  # made for the printed hinge of the default ring
    assert (tmp_path / "calibration_curves.csv").read_text().startswith("case,force_N,")
    assert "k_pp" in capsys.readouterr().out
    assert (tmp_path / "calibration_linear_spring.png").exists()


def _one_line_error(capsys) -> str:
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("multiscale: error:"), err
    return err


def test_contact_force_beyond_small_strain_is_refused(capsys, monkeypatch, tmp_path):
    """Issue 10: --forces 1e7 reported an approach of 22.6 mm on a 20 mm disk."""
    monkeypatch.setenv("MULTISCALE_CACHE_DIR", str(tmp_path))
    assert main(["contact", "--forces", "1e7"]) == 2
    err = _one_line_error(capsys)
    # p0/E = sqrt(P' E / (pi R)) / E; the largest force at 2 %: h pi R (0.02 E)^2 / E
    assert "small-strain" in err and "peak contact strain p0/E is 3.02" in err
    assert f"use forces up to {10 * 3.141592653589793 * 10 * 0.02**2 * 3500:.4g} N" in err
    assert not any(tmp_path.iterdir())  # refused before any mesh


def test_contact_force_past_the_linear_range_warns():
    from multiscale.fem.experiments import ContactSetup, check_contact

    with pytest.warns(UserWarning, match="peak contact strain"):
        check_contact(ContactSetup(), [10.0, 200.0])  # p0/E = 0.013


def test_contact_mesh_too_coarse_for_the_contact_is_refused(capsys):
    """Issue 10: --mesh-size 5 gave half-width 0.000 and a peak of 0.10 MPa (Hertz 3.34)."""
    assert main(["contact", "--mesh-size", "5"]) == 2
    err = _one_line_error(capsys)
    a = (4 * 0.1 * 10 / (3.141592653589793 * 3500)) ** 0.5  # Hertz at 1 N
    assert "too coarse" in err and f"{a:.3g} mm" in err
    assert f"use a mesh size <= {a / 2:.3g} mm" in err


def test_contact_meshes_go_to_the_user_cache_not_the_working_directory(tmp_path, monkeypatch,
                                                                      capsys):
    """Issue 10: contact and calibrate created ./meshes/cache/ where they ran."""
    monkeypatch.delenv("MULTISCALE_MESH_DIR", raising=False)
    monkeypatch.setenv("MULTISCALE_CACHE_DIR", str(tmp_path / "cache"))
    work = tmp_path / "work"
    work.mkdir()
    monkeypatch.chdir(work)
    assert main(["contact", "--forces", "10", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)[0]["force_N"] == 10.0
    assert list(work.iterdir()) == []
    assert list((tmp_path / "cache" / "meshes").glob("disk_quarter-*.msh"))


def test_calibrate_options_set_the_geometry_of_the_record(tmp_path):
    from multiscale.cli import build_parser
    from multiscale.commands.calibrate import _config

    args = build_parser().parse_args(
        ["calibrate", "--disk-diameter", "16.2", "--wall-thickness", "2.5", "--height", "12",
         "--hinge-fillet", "0.4", "--out", str(tmp_path / "c.json")])
    config = _config(args)
    assert (config.disk_diameter_mm, config.wall_thickness_mm, config.thickness_mm,
            config.hinge_fillet_radius_mm) == (16.2, 2.5, 12.0, 0.4)
    # the offset follows the walls, as on the default ring of these walls
    from multiscale.geometry import Ring

    ring = Ring(wall_thickness=2.5, hinge_fillet_radius=0.4)
    assert config.hinge == ring.hinge
    toml = tmp_path / "c.toml"
    toml.write_text("disk_diameter_mm = 30.0\nn_forces = 5\n")
    args = build_parser().parse_args(["calibrate", "--config", str(toml), "--disk-diameter",
                                      "16.2", "--out", str(tmp_path / "c.json")])
    assert (_config(args).disk_diameter_mm, _config(args).n_forces) == (16.2, 5)


@pytest.mark.parametrize("content, match", [
    (None, "does not exist"),
    ("n_forces = [\n", "not valid TOML"),
    ("force_min_n = -1\n", "force_min_n must be > 0 N"),
    ("hinge_max_rotation_rad = 0\n", "must be > 0 rad"),
])
def test_calibrate_bad_config_exits_2(tmp_path, capsys, content, match):
    path = tmp_path / "c.toml"
    if content is not None:
        path.write_text(content)
    assert main(["calibrate", "--config", str(path), "--out", str(tmp_path / "c.json")]) == 2
    assert match in _one_line_error(capsys)
