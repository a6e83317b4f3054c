"""The ring DEM's stiffnesses from the FEM of its own parts (multiscale.ring.calibrated).

Four FEM calibrations in all (a few seconds each): the default ring with the 7-particle
packing's disks (16.205 mm), the same with disks of half the Young's modulus, a ring
with 0.8 mm hinges, and an empty ring (20 mm). Nothing of the FEM is mocked;
``calibrate`` is only wrapped, to count its calls and keep its curves.
"""

import argparse
import json
import logging
import os
import shutil
import time
import warnings

import numpy as np
import pytest

from multiscale.calibration import PLA_YOUNGS_MPA, Calibration
from multiscale.errors import ConfigError, ParameterError
from multiscale.fem import calibrate as fem
from multiscale.fem.calibrate import CalibrationConfig
from multiscale.geometry import Ring
from multiscale.ring import calibrated
from multiscale.ring.calibrated import (
    EMPTY_RING_DISK_DIAMETER_MM,
    StiffnessChoice,
    calibration_cache_dir,
    calibration_cache_path,
    fem_calibration,
)
from multiscale.ring.stiffness import Stiffness

D = 16.205  # the disks of studies/packings/N7 (the main job's fill)


class Counted:
    """``calibrate`` wrapped: counts the calls and keeps the runs (their curves)."""

    def __init__(self):
        self.runs = []

    def __call__(self, *args, **kwargs):
        run = self._calibrate(*args, **kwargs)
        self.runs.append(run)
        return run

    _calibrate = staticmethod(fem.calibrate)


@pytest.fixture
def counted(monkeypatch):
    wrapper = Counted()
    monkeypatch.setattr(fem, "calibrate", wrapper)
    return wrapper


@pytest.fixture(scope="module")
def first(tmp_path_factory, session_cache_dir):
    """A miss then a hit in a fresh cache; the file is then shared with the session cache."""
    root = tmp_path_factory.mktemp("first")
    wrapper = Counted()
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(fem, "calibrate", wrapper)
        start = time.perf_counter()
        miss = fem_calibration(Ring(), D, cache_dir=root)
        miss_s = time.perf_counter() - start
        path = calibration_cache_path(CalibrationConfig.for_ring(Ring(), D), root)
        mtime = path.stat().st_mtime_ns
        start = time.perf_counter()
        hit = fem_calibration(Ring(), D, cache_dir=root)
        hit_s = time.perf_counter() - start
    shared = calibration_cache_dir(session_cache_dir) / path.name
    if not shared.exists():
        shared.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(path, shared)
    return dict(miss=miss, hit=hit, miss_s=miss_s, hit_s=hit_s, path=path, mtime=mtime,
                calls=len(wrapper.runs), run=wrapper.runs[0])


# ---------------------------------------------------------------- the cache
def test_a_miss_computes_and_writes_the_record_a_hit_reads_it_back(first):
    path = first["path"]
    assert first["calls"] == 1  # the hit did not run the FEM
    assert path.parent.name == "calibrations" and path.name.startswith("calibration-D16.205mm-")
    assert Calibration.from_json(path) == first["miss"] == first["hit"]
    assert first["hit"].source == "fem" and first["hit"].disk_diameter_mm == D
    assert path.stat().st_mtime_ns == first["mtime"]
    assert first["miss_s"] < 60.0 and first["hit_s"] < 0.5
    # the cached file is a record as 'multiscale calibrate --out' writes it
    assert Stiffness.from_file(path).k_pp_n_per_mm == first["hit"].k_pp_n_per_mm


def test_the_miss_is_logged_with_the_cache_file(tmp_path, caplog):
    shutil.copytree(calibration_cache_dir(os.environ["MULTISCALE_CACHE_DIR"]),
                    tmp_path / "calibrations")
    with caplog.at_level(logging.INFO, logger="multiscale.ring.calibrated"):
        fem_calibration(Ring(), D, cache_dir=tmp_path)
    assert "FEM calibration for D = 16.2 mm: cached in" in caplog.text


def test_the_cache_folder_follows_the_argument_then_the_environment(tmp_path, monkeypatch):
    assert calibration_cache_dir(tmp_path) == tmp_path / "calibrations"
    monkeypatch.setenv("MULTISCALE_CACHE_DIR", str(tmp_path / "env"))
    assert calibration_cache_dir() == tmp_path / "env" / "calibrations"
    monkeypatch.delenv("MULTISCALE_CACHE_DIR")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert calibration_cache_dir() == tmp_path / "xdg" / "multiscale" / "calibrations"
    monkeypatch.delenv("XDG_CACHE_HOME")
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    assert calibration_cache_dir() == tmp_path / "home" / ".cache" / "multiscale" / "calibrations"


def test_the_key_changes_with_every_parameter_of_the_fem(monkeypatch):
    base = CalibrationConfig.for_ring(Ring(), D)
    variants = [CalibrationConfig.for_ring(Ring(), 16.3),
                CalibrationConfig.for_ring(Ring(), D, particle_youngs_modulus_mpa=700.0),
                CalibrationConfig.for_ring(Ring(), D, wall_youngs_modulus_mpa=700.0),
                CalibrationConfig.for_ring(Ring(hinge_thickness=0.8), D),
                CalibrationConfig.for_ring(Ring(), D, force_max_n=20.0)]
    names = {calibration_cache_path(c, "x").name for c in [base, *variants]}
    assert len(names) == 1 + len(variants)
    assert calibration_cache_path(CalibrationConfig.for_ring(Ring(), D), "x") \
        == calibration_cache_path(base, "x")
    before = calibration_cache_path(base, "x")
    monkeypatch.setattr(calibrated, "RECIPE_VERSION", calibrated.RECIPE_VERSION + 1)
    assert calibration_cache_path(base, "x") != before


@pytest.fixture(scope="module")
def thick(tmp_path_factory):
    """0.8 mm hinges, computed over a corrupt cache file (with its warning)."""
    root = tmp_path_factory.mktemp("corrupt")
    ring = Ring(hinge_thickness=0.8)
    path = calibration_cache_path(CalibrationConfig.for_ring(ring, D), root)
    path.parent.mkdir(parents=True)
    path.write_text('{"k_pp_n_per_mm": 1.0, "trunc')
    with pytest.warns(UserWarning, match="cannot be used.*not valid JSON.*recomputing"):
        record = fem_calibration(ring, D, cache_dir=root)
    return dict(record=record, path=path, ring=ring)


def test_a_corrupt_cache_file_is_recomputed_with_a_warning(thick):
    assert Calibration.from_json(thick["path"]) == thick["record"]
    assert thick["record"].hinge_thickness_mm == 0.8


@pytest.fixture(scope="module")
def soft(tmp_path_factory):
    """Disks of half the modulus, computed where no cache can be written (with a warning)."""
    blocker = tmp_path_factory.mktemp("unwritable") / "a-file"
    blocker.write_text("not a folder")
    with warnings.catch_warnings(), pytest.warns(UserWarning, match="cannot write the FEM"):
        warnings.filterwarnings("ignore", "the force 50 N gives a peak contact strain")
        return fem_calibration(Ring(), D, particle_youngs_modulus_mpa=PLA_YOUNGS_MPA / 2,
                               cache_dir=blocker)


def test_an_unwritable_cache_only_costs_the_cache(soft):
    assert soft.source == "fem" and soft.particle_youngs_modulus_mpa == PLA_YOUNGS_MPA / 2


# -------------------------------------------------------------- the physics
def test_the_power_law_reproduces_the_fem_forces_within_the_fit_error(first):
    """F = k delta^(alpha - 1) at the FEM's approaches is the fit A delta^n: within its
    recorded largest error (slack 1e-9 for the rounding of the exponent)."""
    run, record = first["run"], first["hit"]
    st = StiffnessChoice().resolve(Ring(), np.full(112, D))
    linear = StiffnessChoice(contact_law="linear").resolve(Ring(), np.full(112, D))
    pairs = (("disk-disk", st.k_pp_n_per_mm, st.alpha, linear.k_pp_n_per_mm),
             ("disk-wall", st.k_pb_n_per_mm, st.disk_wall_alpha, linear.k_pb_n_per_mm))
    for case, k, alpha, k_linear in pairs:
        curve = run.fits[case]
        force = k * curve.approach_mm ** (alpha - 1.0)
        rel = np.abs(force / curve.force_n - 1.0)
        bound = record.fit["contacts"][case]["power_max_rel_error"]
        assert rel.max() <= bound + 1e-9, case
        assert bound < 0.03  # a line contact is close to a power law over 1-50 N
        # the linear spring is the record's, and much worse over the same range
        linear_rel = np.abs(k_linear * curve.approach_mm / curve.force_n - 1.0)
        assert linear_rel.max() == pytest.approx(
            record.fit["contacts"][case]["max_rel_error"], rel=1e-9)
        assert linear_rel.max() > 3 * bound
    assert 2.0 < st.alpha < 2.2 and 2.0 < st.disk_wall_alpha < 2.2  # n ~ 1.1
    # wall-wall contact stays a linear penalty: the disk-wall spring, N/mm
    assert st.k_ww_n_per_mm == record.k_pb_n_per_mm


def test_linear_takes_the_record_s_springs_and_its_walls_and_hinges(first):
    record = first["hit"]
    st = StiffnessChoice(contact_law="linear").resolve(Ring(), [D, D])
    assert (st.k_pp_n_per_mm, st.k_pb_n_per_mm, st.alpha, st.disk_wall_alpha) \
        == (record.k_pp_n_per_mm, record.k_pb_n_per_mm, 2.0, 2.0)
    assert st.k_theta_nmm_per_rad == record.k_theta_nmm_per_rad
    assert st.neck_compliance_mm_per_n > 0.0  # the necks of the pulled wall
    assert st.calibration == record and st.source.startswith("fem (cached: ")
    assert st.source.endswith("linear contacts")


def test_the_particles_modulus_sets_the_contact_stiffness(first, soft):
    """Linear elasticity: halving the disks' E doubles the disks' share of the approach,
    up to the logarithm of the line contact (a ~ sqrt(F R / E)). Disk-disk: k_pp halves
    (within 6 %). Disk-wall: the wall (E unchanged) is in series, so the compliance grows
    by the disk's share, about half the disk-disk compliance (one disk on a half-space,
    within 25 %). Walls and hinges stay."""
    stiff = first["hit"]
    assert soft.k_pp_n_per_mm / stiff.k_pp_n_per_mm == pytest.approx(0.5, rel=0.06)
    added = 1.0 / soft.k_pb_n_per_mm - 1.0 / stiff.k_pb_n_per_mm
    assert added == pytest.approx(0.5 / stiff.k_pp_n_per_mm, rel=0.25)
    assert 0.5 < soft.k_pb_n_per_mm / stiff.k_pb_n_per_mm < 1.0
    assert soft.k_theta_nmm_per_rad == pytest.approx(stiff.k_theta_nmm_per_rad, rel=1e-9)
    assert soft.k_s_n_per_mm == pytest.approx(stiff.k_s_n_per_mm, rel=1e-9)


def test_the_hinge_thickness_sets_k_theta_as_the_beam_formula(first, thick):
    """A flexure bends as a beam, k ~ E h t_h^3 / L_h: 0.6 -> 0.8 mm multiplies k_theta by
    about (4/3)^3 = 2.37 (the fillets make it less); the notched beam formula
    (Hinge.beam_stiffness) gives the ratio within 10 %."""
    thin, thick_record = first["hit"], thick["record"]
    ratio = thick_record.k_theta_nmm_per_rad / thin.k_theta_nmm_per_rad
    beam = (thick["ring"].hinge.beam_stiffness(2.0, PLA_YOUNGS_MPA, 10.0)
            / Ring().hinge.beam_stiffness(2.0, PLA_YOUNGS_MPA, 10.0))
    assert ratio == pytest.approx(beam, rel=0.10)
    assert 1.6 < ratio < (0.8 / 0.6) ** 3 * 1.05
    # the contacts do not depend on the hinge
    assert thick_record.k_pp_n_per_mm == pytest.approx(thin.k_pp_n_per_mm, rel=1e-9)


# ------------------------------------------------------------- the choice
def test_the_mean_diameter_is_calibrated_and_a_spread_carries_no_record(first, caplog):
    with caplog.at_level(logging.INFO, logger="multiscale.ring.calibrated"):
        st = StiffnessChoice(contact_law="linear").resolve(Ring(), [D * 0.9, D * 1.1])
    assert st.k_pp_n_per_mm == first["hit"].k_pp_n_per_mm
    assert st.calibration is None  # made for this ring and the mean: nothing to check
    assert "spread by up to 10.0 %" in caplog.text


def test_the_order_of_the_disks_does_not_change_the_key(first, counted):
    rng = np.random.default_rng(0)
    diameters = D * (1.0 + 0.005 * rng.standard_normal(112))
    diameters += D - diameters.mean()
    StiffnessChoice().resolve(Ring(), rng.permutation(diameters))
    StiffnessChoice().resolve(Ring(), np.full(112, D))
    assert counted.runs == []  # both are the cached 16.205 mm record


def test_an_empty_ring_is_calibrated_for_20_mm_disks(counted):
    st = StiffnessChoice().resolve(Ring(), [])
    assert st.calibration.disk_diameter_mm == EMPTY_RING_DISK_DIAMETER_MM == 20.0
    assert "calibration-D20mm-" in st.source
    calls = len(counted.runs)
    StiffnessChoice(contact_law="linear").resolve(Ring(), np.zeros(0))
    assert len(counted.runs) == calls  # cached


def test_overrides_win_over_the_record(first):
    choice = StiffnessChoice(contact_law="linear", overrides=(("k_theta_nmm_per_rad", 0.0),
                                                               ("k_pp_n_per_mm", 100.0)))
    st = choice.resolve(Ring(), [D])
    assert st.k_theta_nmm_per_rad == 0.0 and st.k_pp_n_per_mm == 100.0
    assert st.k_pb_n_per_mm == first["hit"].k_pb_n_per_mm
    assert "k_theta_nmm_per_rad = 0" in st.source
    power = StiffnessChoice(overrides=(("k_pp_n_per_mm", 9000.0), ("alpha", 2.1)))
    st = power.resolve(Ring(), [D])
    assert (st.k_pp_n_per_mm, st.alpha) == (9000.0, 2.1)


def test_default_is_the_closed_forms_with_linear_springs(caplog):
    with caplog.at_level(logging.INFO, logger="multiscale.ring.calibrated"):
        st = StiffnessChoice("default").resolve(Ring(), [D])
    assert st == Stiffness.default() and st.source == "default"
    assert "no power law" in caplog.text
    st = StiffnessChoice("default", "linear", overrides=(("k_pp_n_per_mm", 5.0),)).resolve(
        Ring(), [])
    assert st.k_pp_n_per_mm == 5.0


def test_a_record_file_keeps_its_check_and_its_power_law(first, tmp_path, caplog):
    path = shutil.copy(first["path"], tmp_path / "cal.json")
    st = StiffnessChoice(str(path)).resolve(Ring(), [D])
    assert st.k_pp_n_per_mm == first["hit"].fit["contacts"]["disk-disk"]["power_prefactor"]
    assert st.source.startswith(str(path)) and st.calibration == first["hit"]
    mismatch = StiffnessChoice(str(path), allow_mismatch=True).resolve(Ring(), [30.0])
    assert mismatch.allow_mismatch
    closed = Calibration.default(disk_diameter_mm=D).to_json(tmp_path / "closed.json")
    with caplog.at_level(logging.INFO, logger="multiscale.ring.calibrated"):
        st = StiffnessChoice(str(closed)).resolve(Ring(), [D])
    assert "has no power-law fit" in caplog.text
    assert st.alpha == 2.0 and st.k_pp_n_per_mm == Calibration.default(
        disk_diameter_mm=D).k_pp_n_per_mm


def test_to_dict_is_plain_data():
    choice = StiffnessChoice(overrides=(("k_theta_nmm_per_rad", 0.0),))
    data = choice.to_dict()
    assert json.loads(json.dumps(data)) == data
    assert data == {"calibration": "fem", "contact_law": "power",
                    "particle_youngs_modulus_mpa": PLA_YOUNGS_MPA,
                    "wall_youngs_modulus_mpa": PLA_YOUNGS_MPA, "allow_mismatch": False,
                    "overrides": {"k_theta_nmm_per_rad": 0.0}}
    assert hash(choice) == hash(StiffnessChoice(overrides=(("k_theta_nmm_per_rad", 0.0),)))


@pytest.mark.parametrize("values, error, message", [
    ({"calibration": "no-such.json"}, ConfigError,
     "'no-such.json' is neither 'fem', 'default' nor an existing file"),
    ({"calibration": ""}, ConfigError, "give 'fem'"),
    ({"contact_law": "hertz"}, ParameterError, "contact_law = 'hertz': give 'power'"),
    ({"particle_youngs_modulus_mpa": -1.0}, ParameterError,
     "particle_youngs_modulus_mpa must be > 0 MPa"),
    ({"wall_youngs_modulus_mpa": 0.0}, ParameterError, "wall_youngs_modulus_mpa must be > 0"),
    ({"allow_mismatch": "yes"}, ParameterError, "give true or false"),
    ({"overrides": (("k_foo", 1.0),)}, ParameterError, "'k_foo' is not a stiffness"),
    ({"overrides": 3}, ParameterError, "give (field, value) pairs"),
    ({"overrides": (("k_pb_n_per_mm", -2.0),), "contact_law": "linear"}, ParameterError,
     "k_pb_n_per_mm must be > 0 N/mm, got -2.0"),
    ({"overrides": (("k_pp_n_per_mm", 100.0),)}, ParameterError,
     "prefactor A of the FEM's power law.*--contact-law linear"),
])
def test_bad_choices_are_refused_naming_the_value_and_the_fix(values, error, message):
    with pytest.raises(error, match=message.replace("(", r"\(").replace(")", r"\)")
                       if "*" not in message else message):
        StiffnessChoice(**values)


def test_bad_diameters_are_refused():
    with pytest.raises(ParameterError, match="disk diameters must be finite and > 0 mm"):
        StiffnessChoice("default").resolve(Ring(), [16.0, -1.0])


# ------------------------------------------------------------ the options
def _options(*argv):
    from multiscale.commands._ring_options import add_model_options, stiffness_from_args

    parser = argparse.ArgumentParser()
    add_model_options(parser)
    return stiffness_from_args(parser.parse_args(list(argv)))


def test_the_options_give_a_choice():
    assert _options() == StiffnessChoice()
    choice = _options("--calibration", "default", "--contact-law", "linear", "--k-theta", "0",
                      "--particle-youngs", "700", "--wall-youngs", "1200")
    assert choice == StiffnessChoice("default", "linear", 700.0, 1200.0,
                                     overrides=(("k_theta_nmm_per_rad", 0.0),))


@pytest.mark.parametrize("argv, message", [
    (("--calibration", "nope.json"), "--calibration 'nope.json' is neither"),
    (("--particle-youngs", "0"), "--particle-youngs must be > 0 MPa"),
    (("--wall-youngs", "-5"), "--wall-youngs must be > 0 MPa"),
    (("--k-pp", "100"), "--k-pp overrides the prefactor"),
])
def test_bad_options_name_the_option(argv, message):
    with pytest.raises((ConfigError, ParameterError), match=message):
        _options(*argv)


# ---------------------------------------------------------------- the studies
def test_a_study_s_stiffness_table_is_a_choice(tmp_path):
    from multiscale.studies.spec import StudySpec

    conf = {"configuration": [{"name": "one", "fill": "disk:44.5"}]}
    assert StudySpec.from_mapping(conf, "s.toml").stiffness == StiffnessChoice()
    record = Calibration.default().to_json(tmp_path / "cal.json")
    spec = StudySpec.from_mapping({**conf, "stiffness": {
        "calibration": str(record), "contact_law": "linear", "k_theta_nmm_per_rad": 0.0,
        "allow_mismatch": True}}, "s.toml")
    assert spec.stiffness == StiffnessChoice(str(record), "linear", allow_mismatch=True,
                                             overrides=(("k_theta_nmm_per_rad", 0.0),))
    for table, message in [({"calibration": 3}, "calibration = 3: give a non-empty string"),
                           ({"calibration": "x.json"}, "'x.json' is neither"),
                           ({"contact_law": "hertz"}, "contact_law = 'hertz': must be one of"),
                           ({"particle_youngs_modulus_mpa": "soft"}, "give a number MPa"),
                           ({"k_pp_n_per_mm": -1.0, "contact_law": "linear"},
                            "k_pp_n_per_mm must be > 0"),
                           ({"k_fo": 1.0}, "unknown key")]:
        with pytest.raises(ConfigError, match=rf"s.toml \[stiffness\]: .*{message}"):
            StudySpec.from_mapping({**conf, "stiffness": table}, "s.toml")
