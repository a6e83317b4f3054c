"""The calibration record: closed-form defaults, JSON round trip, clear errors."""

import json

import pytest

from multiscale import ConfigError
from multiscale.calibration import Calibration


def test_default_hinge_and_wall_follow_the_beam_formulas():
    c = Calibration.default()
    assert c.k_theta_nmm_per_rad == pytest.approx(3500 * 10 * 0.6**3 / (12 * 3.0))
    assert c.wall_axial_rigidity_n == pytest.approx(3500 * 2.0 * 10.0)
    assert c.wall_stiffness(20.0) == pytest.approx(c.k_s_n_per_mm)
    assert c.k_pb_n_per_mm == pytest.approx(2 * c.k_pp_n_per_mm)
    assert c.source == "default"


def test_round_trip(tmp_path):
    c = Calibration.default(particle_youngs_modulus_mpa=1200.0, disk_diameter_mm=18.0)
    path = c.to_json(tmp_path / "cal.json")
    assert Calibration.from_json(path) == c


@pytest.mark.parametrize("text, match", [
    ("{", "not valid JSON"),
    ("[]", "JSON object"),
    ('{"k_pp": 3}', "unknown key"),
    ('{"k_pp_n_per_mm": -3}', "k_pp_n_per_mm"),
])
def test_malformed_records_raise(tmp_path, text, match):
    path = tmp_path / "cal.json"
    path.write_text(text)
    with pytest.raises(ConfigError, match=match):
        Calibration.from_json(path)


def test_missing_record(tmp_path):
    with pytest.raises(ConfigError, match="does not exist"):
        Calibration.from_json(tmp_path / "none.json")


def test_unknown_plane():
    data = Calibration.default().to_dict() | {"plane": "3d"}
    with pytest.raises(ConfigError, match="plane"):
        Calibration.from_dict(json.loads(json.dumps(data)))
