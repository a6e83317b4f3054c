"""Bad study files fail at once, before any ramp, naming the file, the key and the fix."""

import dataclasses
import time
from pathlib import Path

import pytest

from multiscale.cli import main
from multiscale.errors import ConfigError
from multiscale.studies.spec import (
    BulkSpec,
    RealisationsSpec,
    ShearSpec,
    StudySpec,
    default_study,
    read_study,
)

STUDIES = Path(__file__).parents[2] / "studies"

GOOD = """title = "t"
[[configuration]]
name = "a"
fill = "disk:45"
[bulk]
steps = 4
[shear]
pressures_mpa = [0.01]
"""

#: (case, TOML text, words the message must hold besides the file name)
BAD = [
    ("wrong type", GOOD.replace("steps = 4", 'steps = "ten"'), ["[bulk]", "steps", "'ten'",
                                                                "integer"]),
    ("missing key", GOOD.replace('fill = "disk:45"\n', ""), ["'fill'", "add fill ="]),
    ("missing configuration", 'title = "t"\n', ["[[configuration]]", "add"]),
    ("unknown key", GOOD.replace("steps = 4", "steps = 4\nstepz = 4"), ["'stepz'",
                                                                        "valid keys"]),
    ("unknown top-level table", GOOD + "[bulkk]\nsteps = 3\n", ["'bulkk'", "valid keys"]),
    ("pressure list as a number", GOOD.replace("pressures_mpa = [0.01]", "pressures_mpa = 0.02"),
     ["pressures_mpa", "pressures_mpa = [0.02]"]),
    ("negative step count", GOOD.replace("pressures_mpa = [0.01]",
                                         "pressures_mpa = [0.01]\nsteps = -2"),
     ["[shear]", "steps = -2", ">= 1"]),
    ("reversed window", GOOD + "force_window_n = [10.0, 2.0]\n",
     ["force_window_n", "reversed", "[2, 10]"]),
    ("empty window", GOOD + "force_window_n = [50.0, 60.0]\n",
     ["force_window_n", "0 of the loading forces", "widen the window"]),
    ("duplicate names", GOOD.replace("[bulk]", '[[configuration]]\nname = "a"\nfill = "disk:44"'
                                     "\n[bulk]"), ["'a'", "twice"]),
    ("colliding names", GOOD.replace('name = "a"', 'name = "A b"').replace(
        "[bulk]", '[[configuration]]\nname = "a-b"\nfill = "disk:44"\n[bulk]'),
     ["'A b'", "'a-b'", "a_b/", "rename"]),
    ("unknown figure", GOOD + '[output]\nfigures = ["bulk", "shaer"]\n',
     ["figures", "'shaer'", "'g_over_b'"]),
    ("not a boolean", GOOD.replace("steps = 4", 'steps = 4\nunload = "yes"'),
     ["unload", "true or false"]),
    ("shear above the bulk ramp", GOOD.replace("[0.01]", "[0.01, 0.5]"),
     ["pressures_mpa", "0.5", "max_pressure_mpa"]),
    ("configuration override", GOOD.replace('fill = "disk:45"',
                                            'fill = "disk:45"\nshear = { steps = 0 }'),
     ["[[configuration]] 1 ('a') shear", "steps = 0"]),
    ("bad fill", GOOD.replace("disk:45", "random:many"), ["fill", "random:25"]),
    ("bad ring", GOOD + "[ring]\nouter_radius = -1\n", ["[ring]", "outer_radius"]),
    ("negative seed", "seed = -1\n" + GOOD, ["seed = -1", ">= 0"]),
    ("no realisation", "realisations = { bulk = 0 }\n" + GOOD,
     ["realisations", "bulk = 0", ">= 1"]),
    ("more shear than bulk realisations", "realisations = { bulk = 2, shear = 3 }\n" + GOOD,
     ["realisations", "shear <= bulk", "bulk = 3, shear = 3"]),
    ("realisations not integers", "realisations = { bulk = 2.5 }\n" + GOOD,
     ["realisations", "bulk = 2.5", "integer"]),
    ("unknown realisations key", "realisations = { bulks = 2 }\n" + GOOD,
     ["realisations", "'bulks'", "valid keys"]),
    ("configuration's realisations", GOOD.replace(
        'fill = "disk:45"', 'fill = "disk:45"\nrealisations = { shear = 11 }'),
     ["[[configuration]] 1 ('a') realisations", "shear = 11", "shear <= bulk"]),
]


@pytest.mark.parametrize(("case", "text", "words"), BAD, ids=[c[0] for c in BAD])
def test_a_bad_study_file_is_refused_at_once(tmp_path, case, text, words):
    path = tmp_path / "bad_study.toml"
    path.write_text(text)
    t = time.perf_counter()
    with pytest.raises(ConfigError) as info:
        read_study(path)
    assert time.perf_counter() - t < 1.0
    message = str(info.value)
    assert message.startswith(str(path)), message
    for word in words:
        assert word in message, (word, message)


@pytest.mark.parametrize(("case", "text", "words"), BAD[:12], ids=[c[0] for c in BAD[:12]])
def test_the_command_stops_before_any_ramp(tmp_path, monkeypatch, capsys, case, text, words):
    import multiscale.studies.runner as runner

    def no_ramp(*args, **kwargs):
        raise AssertionError("a ramp ran before the study file was checked")

    monkeypatch.setattr(runner, "quasi_static", no_ramp)
    path = tmp_path / "bad_study.toml"
    path.write_text(text)
    out = tmp_path / "out"
    t = time.perf_counter()
    assert main(["study", str(path), "--out", str(out)]) == 2
    assert time.perf_counter() - t < 1.0
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("multiscale: error: ") and str(path) in err
    assert not out.exists()


@pytest.mark.parametrize("path", sorted(STUDIES.glob("*.toml")), ids=lambda p: p.name)
def test_the_study_files_are_valid(path):
    t = time.perf_counter()
    study = read_study(path)
    assert time.perf_counter() - t < 1.0
    assert study.configurations and study.source == str(path)
    assert len({c.directory for c in study.configurations}) == len(study.configurations)


def test_a_configuration_overrides_the_study_settings(tmp_path):
    study = StudySpec.from_mapping({"configuration": [
        {"name": "a", "fill": "disk:45", "shear": {"unload": False, "pressures_mpa": [0.02]}},
        {"name": "b", "fill": "disk:45"}], "shear": {"steps": 4}})
    a, b = study.configurations
    assert a.shear == ShearSpec(pressures_mpa=(0.02,), steps=4, unload=False)
    assert b.shear == ShearSpec(steps=4) and b.bulk == BulkSpec() == study.bulk
    assert study.title == "study"


def test_a_configuration_has_its_own_stiffness_over_the_studys():
    """``stiffness = { ... }`` in a configuration: its own table over the study's
    ``[stiffness]`` (softer disks, each their own FEM calibration), the others the
    study's; the models built for them carry it."""
    from multiscale.studies.runner import build_model

    study = StudySpec.from_mapping({
        "stiffness": {"contact_law": "linear"},
        "configuration": [{"name": "pla", "fill": "disk:45"},
                          {"name": "soft", "fill": "disk:45",
                           "stiffness": {"particle_youngs_modulus_mpa": 350.0}}]})
    pla, soft = study.configurations
    assert pla.stiffness is None and study.stiffness_of(pla) is study.stiffness
    own = study.stiffness_of(soft)
    assert own.particle_youngs_modulus_mpa == 350.0 and own.contact_law == "linear"
    stiff, softer = (build_model(study, c).stiffness for c in (pla, soft))
    assert softer.youngs_modulus_mpa == 350.0 and stiff.youngs_modulus_mpa == 3500.0
    # a disk ten times softer: the disk-disk and disk-wall springs softer, by less than
    # ten (the walls' part of the disk-wall contact and the line contact's logarithm)
    for k in ("k_pp_n_per_mm", "k_pb_n_per_mm"):
        assert 1.0 / 10.0 < getattr(softer, k) / getattr(stiff, k) < 1.0 / 2.0


def test_a_configurations_bad_stiffness_is_refused_naming_it():
    with pytest.raises(ConfigError) as info:
        StudySpec.from_mapping({"configuration": [
            {"name": "soft", "fill": "disk:45",
             "stiffness": {"particle_youngs_modulus_mpa": -1.0}}]})
    message = str(info.value)
    assert "'soft'" in message and "particle_youngs_modulus_mpa" in message


def test_the_defaults_are_those_of_the_spec():
    main_job = default_study()
    conf = main_job.configurations[0]
    # the main job: a 20-step cord ramp, shear at 5 pressures to 2 mm, loading only
    assert conf.bulk == BulkSpec(steps=20) and not conf.shear.unload
    assert conf.shear.max_displacement_mm == 2.0 and main_job.friction.active
    assert conf.shear.pressures_mpa == (0.01, 0.02, 0.03, 0.045, 0.06)
    assert conf.shear.force_window_n == (2.0, 10.0) and main_job.force_tolerance_n == 1e-6
    assert conf.realisations == RealisationsSpec(bulk=2, shear=2)  # a reduced ensemble
    quick = default_study(quick=True).configurations[0]
    assert quick.bulk.steps == 10 and quick.shear.steps == 6
    assert quick.realisations == RealisationsSpec(bulk=1, shear=1)
    # the paper's ensemble by default: 10 bulk, 5 sheared; fewer bulk: all sheared
    assert RealisationsSpec() == RealisationsSpec(10, 5) and RealisationsSpec(3).shear == 3


def test_realisations_override_and_seeds():
    study = StudySpec.from_mapping({"seed": 2, "realisations": {"bulk": 4, "shear": 2},
                                    "configuration": [
                                        {"name": "a", "fill": "disk:45", "seed": 3},
                                        {"name": "b", "fill": "disk:45",
                                         "realisations": {"bulk": 2}}]})
    a, b = study.configurations
    assert a.realisations == RealisationsSpec(4, 2) and b.realisations == RealisationsSpec(2, 2)
    seeds = study.seeds_of(a)
    assert seeds[0] == 2003 == study.seed_of(a) == study.as_built(a).seed  # as before
    assert len(set(seeds)) == 4 and all(0 <= s < 2**62 for s in seeds)
    assert seeds == study.seeds_of(a)  # deterministic
    assert study.as_built(a, 3).seed == seeds[3]
    # another master seed or configuration seed: other realisations
    other = dataclasses.replace(study, seed=3)
    assert not set(other.seeds_of(a)) & set(seeds)
    assert not set(study.seeds_of(b)) & set(seeds)


def test_the_number_of_load_steps():
    study = StudySpec.from_mapping({"configuration": [{"name": "a", "fill": "disk:45"}],
                                    "bulk": {"steps": 4, "unload": False},
                                    "shear": {"pressures_mpa": [0.01, 0.02], "steps": 3},
                                    "realisations": {"bulk": 1, "shear": 1}})
    # bulk 0..4 (5 states); per pressure one pressurisation and 0..3..0 (7 states)
    assert study.n_ramps() == 3 and study.n_load_steps() == 5 + 2 * (1 + 7)
    # the paper's ensemble: 10 bulk ramps, 5 of the realisations sheared
    paper = dataclasses.replace(study, configurations=tuple(
        dataclasses.replace(c, realisations=RealisationsSpec()) for c in study.configurations))
    assert paper.n_ramps() == 10 + 5 * 2
    assert paper.n_load_steps() == 10 * 5 + 5 * 2 * (1 + 7)
    bulk = study.configurations[0].bulk
    loads = bulk.loads(study.ring)
    assert len(loads) == bulk.n_states
    assert loads[-1].cord_tension_n == pytest.approx(
        0.07 * study.ring.outer_radius * study.ring.height, rel=1e-15)


def test_a_fill_that_cannot_be_built_stops_the_command_before_any_ramp(tmp_path, monkeypatch,
                                                                        capsys):
    import multiscale.studies.runner as runner

    def no_ramp(*args, **kwargs):
        raise AssertionError("a ramp ran before every fill was built")

    monkeypatch.setattr(runner, "quasi_static", no_ramp)
    path = tmp_path / "study.toml"
    path.write_text(GOOD.replace("[bulk]", '[[configuration]]\nname = "b"\n'
                                 f'fill = "{tmp_path}/none/packings.json:0"\n[bulk]'))
    out = tmp_path / "out"
    assert main(["study", str(path), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "configuration 'b'" in err and "packings.json" in err and str(path) in err
    assert not out.exists()
