"""Regression (CI part): the results of commit 8ccc04c reproduced by the code under test.

Issue 9 reshapes the package (one FIRE, the ring package, the studies package, the FEM
hinge, the CLI) and must not change its results. Each case of ``cases.CASES`` runs a
``multiscale`` command in-process (small runs, about a minute of CPU in all)
and compares what it prints with ``--json`` and the files it writes with the golden
copy made by ``make_golden.py`` on commit 8ccc04c (``data/golden/``, provenance in
``data/golden/MANIFEST.json``):

- enumerations (``enumerate --particles 7|6 --trials 400 --seed 0``): the summary and
  every packing (positions, radii, phi, pressure, contacts, counts) **bitwise**;
- FEM force-approach curves (``contact --case disk-plates|disk-disk|disk-wall``) and the
  calibration record (``calibrate``): approach, half-width, peak pressure per force, the
  fitted springs and the wall's axial stiffness k_s, to 1e-9 relative. The hinge is
  NOT checked: issue 9 moves the FEM hinge to the printed outline on purpose, so its
  moment-rotation curve and k_theta are expected to change (the record's ``k_theta``
  and ``fit.hinge`` are not in the golden data). Note that the disk-wall contact and the
  wall pull mesh a wall with half a hinge at each end (``fem/meshing.py``,
  ``_wall_outline``): if the new outline reaches those meshes, ``contact_disk-wall``,
  the disk-wall entries of the calibration and ``k_s`` change too. That is then an
  intended change, to be judged and, once accepted, regenerated for those cases only
  (``make_golden.py --only contact_disk-wall calibrate`` on the accepting commit);
- ring ramps (``bulk`` with a cord and with a pressure, ``shear``): the printed summary
  and the ramp file (every step's record and every state's coordinates), to 1e-9;
- a reduced study (``data/reduced_study.toml``): its table (P/E, B/E, G/E, G/B, ... per
  pressure) and the columns of every configuration's ``bulk.csv``, ``shear_*.csv``,
  ``table.csv``, to 1e-9.

New fields in the outputs do not matter; a missing or changed number fails, naming its
path (``$.ramp.steps[3].cavity_area_mm2: golden ... != actual ...``), to each case's
tolerance, set by its solver's stopping rule (``cases.RTOL`` 1e-6 for the FEM,
``cases.FIRE_RTOL`` 3e-3 with ``FIRE_ATOL`` 5e-4 for the ring; they were 1e-9 until a
machine of another processor took its solvers elsewhere within those tolerances),
except that values at
round-off level against their column count as zero (see ``compare.py``). A relaxation's
path (FIRE steps, the force it stopped at) and messages are not compared, and a ramp's
steps after a collapse are checked for the collapse only.
"""

import json
from importlib.resources import files

import pytest

from tests.regression import cases
from tests.regression.compare import assert_same, load_golden

BY_NAME = {c.name: c for c in cases.CASES}


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    """Each case run once per module, on demand."""
    done = {}

    def get(name):
        if name not in done:
            done[name] = BY_NAME[name].run(tmp_path_factory.mktemp(name))
        return done[name]

    return get


def _golden(name):
    path = BY_NAME[name].golden_path
    if not path.exists():
        pytest.fail(f"golden file {path} is missing: run tests/regression/make_golden.py "
                    "on the reference commit")
    return load_golden(path)


@pytest.mark.parametrize("particles", [7, 6])
def test_enumeration_is_reproduced_bitwise(results, particles):
    name = f"enumerate_N{particles}_400"
    assert_same(_golden(name), results(name), rtol=0.0, what=name)


@pytest.mark.parametrize("case", ["disk-plates", "disk-disk", "disk-wall"])
def test_fem_contact_curve_is_reproduced(results, case):
    name = f"contact_{case}"
    assert_same(_golden(name), results(name), rtol=cases.RTOL, what=name)


WALL_AXIAL = ("k_s_n_per_mm", "wall_axial_rigidity_n")


def test_calibration_contact_springs_are_reproduced(results):
    """The calibration record's contact springs and fits, and its contact curves (the
    hinge, expected to change, is not compared; the wall's axial stiffness is below)."""
    golden = _golden("calibrate")
    golden["record"] = {k: v for k, v in golden["record"].items() if k not in WALL_AXIAL}
    assert golden["record"]["fit"]["contacts"], "golden record without contact fits"
    assert_same(golden, results("calibrate"), rtol=cases.RTOL, what="calibration record")


def test_calibration_wall_axial_stiffness_is_reproduced(results):
    golden = _golden("calibrate")["record"]
    wall = {k: golden[k] for k in WALL_AXIAL}
    assert_same(wall, results("calibrate")["record"], rtol=cases.RTOL,
                what="wall axial stiffness (FEM wall pull)")


RAMPS = ["bulk_cord_N7", "bulk_pressure_disk45", "shear_N7"]
#: Ramps whose last steps follow a collapse: the state a collapsing ring folds into is
#: picked by round-off (another machine's folds another way: the 45 mm disks' ring under
#: 0.05 MPa, node 0 at x = 90.2 mm on the machine that stored it, 103.8 mm on a 2-core
#: AMD EPYC), so those steps are checked for the collapse itself, not compared.
COLLAPSES_AT = {"bulk_pressure_disk45": 4}


def _without(tree, keys=cases.VOLATILE):
    """``tree`` without the keys the comparison leaves out, at any depth."""
    if isinstance(tree, dict):
        return {k: _without(v, keys) for k, v in tree.items() if k not in keys}
    if isinstance(tree, list):
        return [_without(v, keys) for v in tree]
    return tree


def _before_collapse(name, golden, actual, steps_key):
    """The golden and actual ramps up to the collapse of :data:`COLLAPSES_AT` (and a check
    that both collapsed there: the cavity's area strain jumps tenfold)."""
    at = COLLAPSES_AT.get(name)
    if at is None:
        return golden, actual
    for ramp in (golden, actual):
        strain = [abs(step["area_strain"]) for step in ramp[steps_key]]
        assert len(strain) == at + 1 and strain[at] > 10 * strain[at - 1], (name, strain)
    cut = lambda ramp: {k: (v[:at] if k in (steps_key, "states") else v)  # noqa: E731
                        for k, v in ramp.items()}
    return cut(golden), cut(actual)


@pytest.mark.parametrize("name", RAMPS)
def test_ring_ramp_summary_is_reproduced(results, name):
    """What ``bulk``/``shear --json`` print: per step P, strain, B/E or stress, G/E."""
    golden, actual = _before_collapse(name, _without(_golden(name)["json"]),
                                      results(name)["json"], "steps")
    assert_same(golden, actual, rtol=BY_NAME[name].rtol, what=f"{name} --json",
                atol=cases.FIRE_ATOL)


@pytest.mark.parametrize("name", RAMPS)
def test_ring_ramp_file_is_reproduced(results, name):
    """The ramp written with ``--out``: every step's record and every state."""
    golden = _without(_golden(name)["ramp"])
    assert golden["states"] and golden["steps"], "golden ramp without states"
    actual = results(name)["ramp"]
    if name in COLLAPSES_AT:  # the ramp file's steps hold the cavity's area, not strain
        for ramp in (golden, actual):
            area = [step["cavity_area_mm2"] for step in ramp["steps"]]
            for step in ramp["steps"]:
                step["area_strain"] = 1.0 - step["cavity_area_mm2"] / area[0]
    golden, actual = _before_collapse(name, golden, actual, "steps")
    assert_same(golden, actual, rtol=BY_NAME[name].rtol, what=f"{name} --out ramp",
                atol=cases.FIRE_ATOL)


def test_reduced_study_table_is_reproduced(results):
    golden = _golden("study_reduced")["table"]
    rows = [r for conf in golden["configurations"].values() for r in conf]
    assert len(rows) == 4 and all("G_over_B" in r for r in rows)
    assert_same(golden, results("study_reduced")["table"], rtol=BY_NAME["study_reduced"].rtol,
                what="reduced study table (--json)", atol=cases.FIRE_ATOL)


def test_reduced_study_csv_columns_are_reproduced(results):
    golden = _golden("study_reduced")["csv"]
    for conf in golden.values():
        assert {"bulk.csv", "table.csv"} <= set(conf) and any(
            n.startswith("shear_") for n in conf)
    assert_same(golden, results("study_reduced")["csv"], rtol=BY_NAME["study_reduced"].rtol,
                what="reduced study CSV files", atol=cases.FIRE_ATOL)


@pytest.mark.parametrize("particles", [6, 7])
def test_shipped_packings_are_the_stored_ones(particles):
    """The package data that the slow test reruns is the one stored at 8ccc04c."""
    golden = load_golden(cases.DATA / "golden" / f"enumerate_N{particles}_10000.json")
    shipped = files("multiscale") / "data" / "packings" / f"N{particles}" / "packings.json"
    packings = json.loads(shipped.read_text(encoding="utf-8"))
    assert len(packings) == golden["packings_count"] == golden["summary"]["unique"]
    assert cases.canonical_sha256(packings) == golden["packings_sha256"], (
        f"the shipped N{particles} packings differ from those stored at 8ccc04c")
