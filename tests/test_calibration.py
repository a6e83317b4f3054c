"""The calibration record: closed-form defaults, JSON round trip, clear errors, and the
check that a record applies to the ring and fill it is given to."""

import json
import warnings

import pytest

from multiscale import ConfigError
from multiscale.calibration import MADE_FOR, Calibration, check_applies
from multiscale.geometry import Ring


def test_default_hinge_and_wall_follow_the_beam_formulas():
    c = Calibration.default()
    assert c.k_theta_nmm_per_rad == pytest.approx(3500 * 10 * 0.6**3 / (12 * 3.0))
    assert c.wall_axial_rigidity_n == pytest.approx(3500 * 2.0 * 10.0)
    assert c.wall_stiffness(20.0) == pytest.approx(c.k_s_n_per_mm)
    assert c.k_pb_n_per_mm == pytest.approx(2 * c.k_pp_n_per_mm)
    assert c.source == "default"


def test_default_record_is_made_for_the_default_ring():
    c = Calibration.default()
    assert c.hinge == Ring().hinge
    assert check_applies(c, Ring(), [20.0]) == []


def test_round_trip(tmp_path):
    c = Calibration.default(particle_youngs_modulus_mpa=1200.0, disk_diameter_mm=18.0)
    path = c.to_json(tmp_path / "cal.json")
    assert Calibration.from_json(path) == c
    assert set(MADE_FOR) <= set(json.loads(path.read_text()))


@pytest.mark.parametrize("text, match", [
    ("{", "not valid JSON"),
    ("[]", "JSON object"),
    ('{"k_pp": 3}', "unknown key"),
])
def test_malformed_records_raise(tmp_path, text, match):
    path = tmp_path / "cal.json"
    path.write_text(text)
    with pytest.raises(ConfigError, match=match):
        Calibration.from_json(path)


@pytest.mark.parametrize("key, value, match", [
    ("k_pp_n_per_mm", -3, "k_pp_n_per_mm must be > 0 N/mm, got -3"),
    ("particle_youngs_modulus_mpa", 0.0, "must be > 0 MPa"),
    ("hinge_offset_mm", -1.0, "hinge_offset_mm must be a length >= 0 mm"),
])
def test_bad_values_name_the_unit(tmp_path, key, value, match):
    path = tmp_path / "cal.json"
    path.write_text(json.dumps(Calibration.default().to_dict() | {key: value}))
    with pytest.raises(ConfigError, match=match):
        Calibration.from_json(path)


def test_missing_record(tmp_path):
    with pytest.raises(ConfigError, match="does not exist"):
        Calibration.from_json(tmp_path / "none.json")


def test_unknown_plane():
    data = Calibration.default().to_dict() | {"plane": "3d"}
    with pytest.raises(ConfigError, match="plane"):
        Calibration.from_dict(json.loads(json.dumps(data)))


@pytest.mark.parametrize("missing", [("hinge_fillet_radius_mm", "hinge_offset_mm"),
                                     ("disk_diameter_mm",), ("plane", "poisson_ratio")])
def test_old_records_without_geometry_are_refused_with_how_to_remake(tmp_path, missing):
    data = Calibration.default().to_dict()
    for key in missing:
        del data[key]
    path = tmp_path / "old.json"
    path.write_text(json.dumps(data))
    with pytest.raises(ConfigError) as info:
        Calibration.from_json(path)
    text = str(info.value)
    assert all(key in text for key in missing)
    assert f"multiscale calibrate --out {path}" in text and "remake" in text


# ------------------------------------------------------------ check_applies
def test_a_record_for_other_disks_is_refused_with_the_command_to_remake():
    record = Calibration.default(disk_diameter_mm=20.0)
    with pytest.raises(ConfigError) as info:
        check_applies(record, Ring(), [16.205] * 7)
    text = str(info.value)
    assert "calibration made for 20.0 mm disks, the fill has 16.2 mm disks" in text
    assert "multiscale calibrate --disk-diameter 16.2" in text and "allow_mismatch" in text
    # 1 % in diameter is the tolerance (the contact's stiffness goes as ln R)
    assert check_applies(record, Ring(), [20.15]) == []
    with pytest.raises(ConfigError):
        check_applies(record, Ring(), [20.25])


@pytest.mark.parametrize("ring, what, option", [
    (Ring(wall_thickness=3.0), "walls 2 mm thick, the ring has 3 mm thick", "--wall-thickness 3"),
    (Ring(height=12.0), "parts 10 mm high, the ring has 12 mm high", "--height 12"),
    (Ring(hinge_thickness=0.8), "necks 0.6 mm thick", "--hinge-thickness 0.8"),
    (Ring(hinge_length=2.0), "necks 3 mm long", "--hinge-length 2"),
    (Ring(hinge_fillet_radius=0.3), "fillets of 0.5 mm", "--hinge-fillet 0.3"),
    (Ring(hinge_offset=3.0), "hinges 2.277 mm from the node", "--hinge-offset 3"),
])
def test_a_record_for_other_walls_or_hinges_is_refused(ring, what, option):
    with pytest.raises(ConfigError) as info:
        check_applies(Calibration.default(), ring, [20.0])
    text = str(info.value)
    assert what in text and option in text


def test_allow_mismatch_warns_and_names_every_mismatch():
    ring = Ring(wall_thickness=3.0)
    with pytest.warns(UserWarning, match="does not match: .*walls.*44.0 mm disks"):
        found = check_applies(Calibration.default(), ring, [44.0], allow_mismatch=True)
    # thicker walls also move the hinge's offset from the hub
    assert len(found) == 3 and "hinges 2.277 mm from the node" in found[1]


def test_no_record_and_an_empty_fill_always_apply():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert check_applies(None, Ring(wall_thickness=3.0), [44.0]) == []
        assert check_applies(Calibration.default(), Ring(), []) == []


def test_the_ring_model_refuses_a_record_of_other_disks(tmp_path, capsys):
    """The check runs where the ring reads a record (RingModel.build), and on the command
    line before any work."""
    from multiscale.cli import main
    from multiscale.ring.model import RingModel, Stiffness

    path = Calibration.default(disk_diameter_mm=20.0).to_json(tmp_path / "cal.json")
    with pytest.raises(ConfigError, match="the fill has 43.7 mm disks"):
        RingModel.build(Ring(), "disk:44", Stiffness.from_file(path))
    with pytest.warns(UserWarning, match="43.7 mm disks"):
        model = RingModel.build(Ring(), "disk:44", Stiffness.from_file(path,
                                                                       allow_mismatch=True))
    assert model.n_disks == 16
    matching = Calibration.default(disk_diameter_mm=44.0).to_json(tmp_path / "cal44.json")
    assert RingModel.build(Ring(), "disk:44", Stiffness.from_file(matching)).n_disks == 16
    # the closed-form defaults carry no record: nothing to check
    assert RingModel.build(Ring(), "disk:44").n_disks == 16
    assert main(["bulk", "--fill", "disk:44", "--calibration", str(path), "--steps", "1"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "calibration made for 20.0 mm disks" in err
