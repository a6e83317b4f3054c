"""Calibration: spring fits, the record's round trip, the ring DEM reads it."""

import numpy as np
import pytest

from multiscale import ConfigError
from multiscale.calibration import Calibration
from multiscale.fem.calibrate import CalibrationConfig, calibrate, fit_springs


def test_fit_of_an_exact_linear_spring_has_no_error():
    f = np.geomspace(1, 50, 10)
    fit = fit_springs(f, f / 123.0)
    assert fit.k_n_per_mm == pytest.approx(123.0)
    assert fit.max_rel_error < 1e-12
    assert fit.power_exponent == pytest.approx(1.0)


def test_fit_of_a_power_law():
    d = np.geomspace(1e-4, 1e-2, 10)
    fit = fit_springs(7.0 * d**1.5, d)
    assert fit.power_exponent == pytest.approx(1.5)
    assert fit.power_max_rel_error < 1e-9
    assert fit.max_rel_error > 0.3  # a linear spring cannot follow


@pytest.fixture(scope="module")
def run(mesh_dir):
    return calibrate(CalibrationConfig(n_forces=6), mesh_dir=mesh_dir)


def test_calibration_record_round_trips_and_the_dem_loads_it(run, tmp_path):
    record = run.calibration
    assert record.source == "fem"
    path = record.to_json(tmp_path / "calibration.json")
    again = Calibration.from_json(path)
    assert again == record
    from multiscale.ring.model import Stiffness

    stiffness = Stiffness.from_file(path)
    assert stiffness.k_pp_n_per_mm == pytest.approx(record.k_pp_n_per_mm)
    assert stiffness.k_pb_n_per_mm == pytest.approx(record.k_pb_n_per_mm)
    assert stiffness.k_theta_nmm_per_rad == pytest.approx(record.k_theta_nmm_per_rad)


def test_calibrated_values_are_physical(run):
    c = run.calibration
    fit = c.fit
    # two equal disks: same as one disk between plates (symmetry)
    assert c.k_pp_n_per_mm == pytest.approx(fit["k_pp_from_plates_n_per_mm"], rel=0.01)
    # a PLA wall is softer than a rigid plate
    assert c.k_pb_n_per_mm < fit["k_pb_rigid_plate_n_per_mm"]
    assert c.wall_axial_rigidity_n == pytest.approx(c.k_s_n_per_mm * c.k_s_length_mm)
    for errors in fit["linear_spring_errors"].values():
        assert 0.0 < errors["rms_rel_error"] <= errors["max_rel_error"]
    # the contacts stiffen a little faster than linearly (Hertz line contact: F ~ d / ln)
    for summary in fit["contacts"].values():
        assert 1.0 < summary["power_exponent"] < 1.2


def test_config_file(tmp_path):
    path = tmp_path / "c.toml"
    path.write_text("[calibration]\nparticle_youngs_modulus_mpa = 1200.0\nplane = 'strain'\n")
    config = CalibrationConfig.from_toml(path)
    assert config.particle.effective_modulus_mpa == pytest.approx(1200.0 / (1 - 0.35**2))
    path.write_text("k_pp = 3\n")
    with pytest.raises(ConfigError, match="unknown key"):
        CalibrationConfig.from_toml(path)
    path.write_text("poisson_ratio = 0.7\n")
    with pytest.raises(ConfigError, match="0.5"):
        CalibrationConfig.from_toml(path)


def test_the_record_is_made_for_the_printed_ring_and_applies_to_it(run):
    from multiscale.calibration import check_applies
    from multiscale.geometry import Ring

    ring = Ring()
    assert CalibrationConfig.for_ring(ring, 20.0, n_forces=6) == CalibrationConfig(n_forces=6)
    record = run.calibration
    assert record.hinge == ring.hinge and record.wall_thickness_mm == ring.wall_thickness
    assert check_applies(record, ring, [20.0]) == []
    with pytest.raises(ConfigError, match="16.2 mm disks"):
        check_applies(record, ring, [16.205])
    # k_theta of the printed hinge: a little below the beam over the neck and fillets
    beam = record.fit["hinge"]["beam_formula_nmm_per_rad"]
    assert beam == pytest.approx(ring.hinge.beam_stiffness(2.0, 3500.0, 10.0))
    assert 0.9 * beam < record.k_theta_nmm_per_rad < beam
