"""Studies: a reduced study runs, its outputs round-trip, a second run resumes."""

import json
import time
from pathlib import Path

import numpy as np
import pytest

from multiscale.errors import ConfigError
from multiscale.io.vtu import read_state_vtu
from multiscale.ring.loads import Ramp
from multiscale.studies.analysis import read_csv
from multiscale.studies.runner import Study, run_study

PACKING = Path(__file__).parents[1] / "dem" / "data" / "n7_packing.json"
STUDIES = Path(__file__).parents[2] / "studies"


def reduced(fill=f"{PACKING}:0", name="7 particles"):
    return Study.from_dict({
        "title": "reduced", "configuration": [{"name": name, "fill": fill}],
        "bulk": {"load": "cord", "max_pressure_mpa": 0.03, "steps": 4},
        "shear": {"pressures_mpa": [0.01, 0.02], "max_force_n": 6.0, "steps": 3,
                  "force_window_n": [1.0, 6.0]}})


def test_reduced_study_writes_everything_and_round_trips(tmp_path):
    result = run_study(reduced("disk:45", "one 45 mm disk"), tmp_path)
    d = tmp_path / "one_45_mm_disk"
    for name in ("bulk.csv", "shear_0.01.csv", "table.csv", "bulk.json", "start.vtu",
                 "bulk_max_load.vtu", "shear_0.02_max_force.vtu"):
        assert (d / name).exists(), name
    for name in ("bulk.png", "shear.png", "g_over_b.png", "summary.md"):
        assert (tmp_path / name).exists()
    conf = result.configurations[0]
    # CSV
    bulk = read_csv(d / "bulk.csv")
    assert np.allclose(bulk["area_strain"][1:], 1 - conf.bulk.column("cavity_area_mm2")[1:]
                       / conf.bulk.steps[0].cavity_area_mm2)
    # JSON ramp
    back = Ramp.from_json(d / "bulk.json")
    assert back.steps == conf.bulk.steps
    assert np.array_equal(back.states, conf.bulk.states)
    # VTU via meshio
    vtu = read_state_vtu(d / "bulk_max_load.vtu")
    top = int(np.argmax(conf.bulk.column("cord_tension_n")))
    assert np.allclose(vtu["disk_centres"], conf.model.disks_of(conf.bulk.states[top]))
    assert np.allclose(vtu["disk_radii"], conf.model.radii_mm)
    assert len(vtu["walls"]) == conf.model.ring.n_bonds
    c = conf.model.contacts(conf.bulk.states[top], threshold_n=1e-4)
    assert np.allclose(np.sort(vtu["contact_forces"]),
                       np.sort(np.concatenate([c["pp_force"], c["pw_force"]])))
    table = json.loads((d / "table.json").read_text())
    assert [r["pressure_mpa"] for r in table["rows"]] == [0.01, 0.02]
    summary = (tmp_path / "summary.md").read_text()
    assert "| one 45 mm disk |" in summary and "Trends" in summary
    assert "Verdict on the paper's four trends" in summary
    assert "G nearly constant for the 45 mm single disk" in summary
    assert table["perturbation_entropy"]["shear"] == [[0, 2, 0], [0, 2, 1]]
    # sign conventions: the loaded segment moves along the dead force at every loading
    # step (positive work of the force), and the signed strain of the first sheared step
    # is its norm (positive) by construction
    for p in (0.01, 0.02):
        ramp = next(r for r in conf.shears if r.steps[0].pressure_mpa == p)
        top = int(np.argmax(ramp.column("shear_force_n")))
        assert np.all(np.diff(ramp.column("shear_displacement_mm")[: top + 1]) > 0)
        curve = read_csv(d / f"shear_{p:g}.csv")
        assert curve["strain"][1] > 0 and curve["strain"][1] == pytest.approx(
            curve["strain_norm"][1], rel=1e-12)
        assert np.all(np.abs(curve["strain"]) <= curve["strain_norm"] + 1e-15)


def test_a_second_run_resumes_from_the_saved_ramps(tmp_path):
    study = reduced("disk:45", "d")
    run_study(study, tmp_path)
    t = time.perf_counter()
    again = run_study(study, tmp_path)
    assert time.perf_counter() - t < 10.0
    assert again.configurations[0].bulk.steps[0].cavity_area_mm2 > 0


@pytest.mark.slow
def test_the_seven_particle_ring_study(tmp_path):
    result = run_study(reduced(), tmp_path)
    rows = result.table()["configurations"]["7 particles"]
    assert len(rows) == 2 and all(r["B_over_E"] > 0 for r in rows)


@pytest.mark.parametrize("path", sorted(STUDIES.glob("*.toml")))
def test_study_files_parse(path):
    study = Study.from_toml(path)
    assert study.configurations and study.bulk_settings()["steps"] > 0


def test_bad_study_keys():
    with pytest.raises(ConfigError, match="unknown key"):
        Study.from_dict({"configuration": [{"name": "a", "fill": "empty"}], "bulkk": {}})
    with pytest.raises(ConfigError, match="configuration"):
        Study.from_dict({"title": "x"})


def test_a_configuration_can_override_the_study_settings():
    study = Study.from_dict({"configuration": [
        {"name": "a", "fill": "disk:45", "shear": {"unload": False, "pressures_mpa": [0.02]}},
        {"name": "b", "fill": "disk:45"}], "shear": {"steps": 4}})
    a, b = study.configurations
    assert study.shear_settings(a)["unload"] is False and study.shear_settings(a)["steps"] == 4
    assert study.shear_settings(a)["pressures_mpa"] == [0.02]
    assert study.shear_settings(b)["unload"] is True
    with pytest.raises(ConfigError, match="unknown key"):
        Study.from_dict({"configuration": [{"name": "a", "fill": "x", "shear": {"stepz": 1}}]})
