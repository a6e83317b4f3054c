"""Ensembles of as-built realisations: the answer does not depend on the number of
workers, the same seeds give the same ensemble, another master seed another one, and
every output records the realisations' seeds."""

import json
import re

import numpy as np
import pytest

from multiscale.io.csv import read_csv
from multiscale.ring import Ramp
from multiscale.studies.pipeline import run_study
from multiscale.studies.runner import run_realisation
from multiscale.studies.spec import StudySpec

#: Two realisations of one 45 mm disk per cell, the first sheared: 3 bulk states each
#: and one shear ramp of 2 steps, the walls as hinged bars (seconds, not a minute) and no
#: stability check: the tiniest ensemble there is.
TINY = {"title": "tiny ensemble", "seed": 1, "realisations": {"bulk": 2, "shear": 1},
        "segment_length_mm": "none",
        "configuration": [{"name": "one 45 mm disk", "fill": "disk:45"}],
        "bulk": {"max_pressure_mpa": 0.02, "steps": 2, "unload": False, "stability": False},
        "shear": {"pressures_mpa": [0.02], "max_force_n": 2.0, "steps": 2, "unload": False,
                  "force_window_n": [0.5, 2.0], "stability": False,
                  "max_displacement_mm": 0.5},
        "output": {"figures": ["g_over_b"]}}


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    spec = StudySpec.from_mapping(TINY, source="tiny")
    serial = run_study(spec, tmp_path_factory.mktemp("serial"), workers=1)
    parallel = run_study(spec, tmp_path_factory.mktemp("parallel"), workers=2)
    return spec, serial, parallel


def _ramps(out):
    return {str(p.relative_to(out)): json.loads(p.read_text())
            for p in sorted(out.glob("*/r*/*.json")) if p.name != "table.json"}


def _summary(out):
    text = (out / "summary.md").read_text()
    return re.sub(r"Computed in [0-9.]+ s", "Computed in ... s", text)


def test_the_answer_does_not_depend_on_the_number_of_workers(tiny):
    _, serial, parallel = tiny
    assert serial.workers == 1 and parallel.workers == 2
    a, b = serial.out, parallel.out
    assert (a / "table.csv").read_text() == (b / "table.csv").read_text()
    assert (a / "table.json").read_text() == (b / "table.json").read_text()
    assert _summary(a) == _summary(b)
    # the same seeds give the same ramps, bit for bit (JSON floats are exact reprs)
    ramps = _ramps(a)
    assert sorted(ramps) == ["one_45_mm_disk/r0/bulk.json", "one_45_mm_disk/r0/shear_0.02.json",
                             "one_45_mm_disk/r1/bulk.json"]
    assert ramps == _ramps(b)
    assert [r.realisation for r in serial.runs] == [0, 1] == [r.realisation
                                                                for r in parallel.runs]


def test_the_realisations_are_seeded_and_recorded(tiny):
    spec, serial, _ = tiny
    conf = spec.configurations[0]
    seeds = spec.seeds_of(conf)
    assert seeds[0] == 1000 and seeds[1] != seeds[0]  # realisation 0: the seed of before
    out = serial.out / conf.directory
    for k, seed in enumerate(seeds):
        assert json.loads((out / f"r{k}" / "bulk.json").read_text())["seed"] == seed
        table = json.loads((out / f"r{k}" / "table.json").read_text())
        assert table["seed"] == seed == table["as_built"]["seed"] and table["realisation"] == k
    assert json.loads((out / "table.json").read_text())["seeds"] == list(seeds)
    assert serial.table()["realisations"][conf.name] == {"bulk": 2, "shear": 1,
                                                         "seeds": list(seeds)}
    assert ", ".join(map(str, seeds)) in (serial.out / "summary.md").read_text()
    # the two as-built rings differ, and so do their bulk ramps; only r0 is sheared
    r0, r1 = serial.runs
    assert not np.array_equal(r0.bulk.states, r1.bulk.states)
    assert r0.sheared and not r1.sheared and not (out / "r1" / "shear_0.02.json").exists()


def test_the_ensemble_table_is_the_mean_of_the_realisations(tiny):
    spec, serial, _ = tiny
    d = serial.out / spec.configurations[0].directory
    ensemble = read_csv(d / "table.csv")
    r0, r1 = (read_csv(d / f"r{k}" / "table.csv") for k in (0, 1))
    b = np.array([r0["B_over_E"][0], r1["B_over_E"][0]])
    assert np.all(b > 0)
    assert ensemble["B_over_E"][0] == pytest.approx(b.mean(), rel=1e-12)
    assert ensemble["B_over_E_std"][0] == pytest.approx(b.std(ddof=1), rel=1e-12)
    assert ensemble["B_over_E_n"][0] == 2
    # G: over the sheared realisation only (r1 is not sheared: its G is NaN)
    assert np.isnan(r1["G_over_E"][0]) and ensemble["G_over_E_n"][0] == 1
    assert ensemble["G_over_E"][0] == r0["G_over_E"][0]
    assert np.isnan(ensemble["G_over_E_std"][0])


def test_another_master_seed_gives_other_ramps(tiny, tmp_path):
    spec, serial, _ = tiny
    other = StudySpec.from_mapping({**TINY, "seed": 2}, source="tiny")
    run = run_realisation(other, 0, 1, tmp_path)  # a bulk ramp only (not sheared)
    assert run.seed != serial.runs[1].seed
    assert run.bulk.states.shape == serial.runs[1].bulk.states.shape
    assert not np.array_equal(run.bulk.states, serial.runs[1].bulk.states)
    # and the same seed again reads back, or recomputes, the very same ramp
    again = run_realisation(spec, 0, 1, tmp_path / "again")
    assert again.reused == 0
    assert np.array_equal(again.bulk.states, serial.runs[1].bulk.states)
    saved = Ramp.from_json(serial.out / "one_45_mm_disk" / "r1" / "bulk.json")
    assert np.array_equal(saved.states, again.bulk.states)


def test_a_rerun_reads_every_ramp_back(tiny):
    spec, serial, _ = tiny
    before = (serial.out / "table.csv").read_text()
    again = run_study(spec, serial.out, workers=1)
    assert again.reused == spec.n_ramps() == 3
    assert (serial.out / "table.csv").read_text() == before


def test_the_heaviest_tasks_start_first():
    """By load steps, sheared realisations (7 steps here) before the others (3); with the
    rows of each configuration's model as weights, a configuration four times heavier
    goes first, even its unsheared realisation (3 x 400 > 7 x 100)."""
    from multiscale.studies.runner import task_order

    two = dict(TINY, configuration=[{"name": "small", "fill": "disk:45"},
                                    {"name": "large", "fill": "disk:44"}])
    spec = StudySpec.from_mapping(two, source="two")
    assert task_order(spec) == [(0, 0), (1, 0), (0, 1), (1, 1)]
    assert task_order(spec, rows=[100, 400]) == [(1, 0), (1, 1), (0, 0), (0, 1)]


def test_the_summary_says_how_every_shear_ramp_ended(tiny):
    """One line per configuration: the sheared realisations' ramps counted by the reason
    their loading stopped, the same as the ramps' own records."""
    _, serial, _ = tiny
    reasons = [json.loads(p.read_text())["ended"].split(":")[0]
               for p in sorted(serial.out.glob("*/r*/shear_*.json"))]
    assert reasons
    counts = {r: reasons.count(r) for r in sorted(set(reasons))}
    line = f"| one 45 mm disk | {len(reasons)} | " + ", ".join(
        f"{k} {v}" for k, v in counts.items()) + " |"
    assert line in (serial.out / "summary.md").read_text()
