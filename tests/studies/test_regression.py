"""The study code reproduces the numbers of commit 8ccc04c (``data/reference.json``).

``data/make_reference.py`` wrote the reference with the code of that commit; here the
same reduced study (two configurations, cord ramp, shear at two pressures, one
configuration with its own shear settings) runs through the current spec, runner,
analysis and report, and every number of its CSV files must agree to 1e-9 relative
(FIRE is deterministic; the tolerance only allows for reordered floating-point sums).
"""

import json
from pathlib import Path

import numpy as np
import pytest

from multiscale.io.csv import read_csv
from multiscale.studies.pipeline import run_study
from multiscale.studies.spec import StudySpec

DATA = Path(__file__).parent / "data"
ROOT = Path(__file__).parents[2]


@pytest.fixture(scope="module")
def reference_run(tmp_path_factory):
    ref = json.loads((DATA / "reference.json").read_text())
    study = json.loads(json.dumps(ref["study"]))
    for conf in study["configuration"]:
        if conf["fill"].startswith("tests/"):
            conf["fill"] = str(ROOT / conf["fill"])
    out = tmp_path_factory.mktemp("reference")
    result = run_study(StudySpec.from_mapping(study, source="reference"), out)
    return ref, result, out


def _close(actual, expected, what):
    actual, expected = np.asarray(actual, dtype=float), np.asarray(expected, dtype=float)
    assert actual.shape == expected.shape, what
    assert np.array_equal(np.isnan(actual), np.isnan(expected)), what
    ok = ~np.isnan(expected)
    np.testing.assert_allclose(actual[ok], expected[ok], rtol=1e-9, atol=1e-300, err_msg=what)


def test_the_reduced_study_reproduces_commit_8ccc04c(reference_run):
    ref, result, out = reference_run
    assert [c.name for c in result.analysis.configurations] == list(ref["configurations"])
    for conf in result.spec.configurations:
        expected = ref["configurations"][conf.name]
        d = out / conf.directory
        bulk, table = read_csv(d / "bulk.csv"), read_csv(d / "table.csv")
        for key, values in expected["bulk"].items():
            _close(bulk[key], values, f"{conf.name} bulk {key}")
        for key, values in expected["table"].items():
            _close(table[key], values, f"{conf.name} table {key}")
        for p, columns in expected["shear"].items():
            shear = read_csv(d / f"shear_{p}.csv")
            for key, values in columns.items():
                _close(shear[key], values, f"{conf.name} shear {p} {key}")


def test_the_reference_rows_are_the_analysis_rows(reference_run):
    ref, result, _ = reference_run
    for conf in result.analysis.configurations:
        g = [r.G_mpa for r in conf.rows]
        _close(g, ref["configurations"][conf.name]["table"]["G_mpa"], conf.name)
