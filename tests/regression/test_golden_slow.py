"""Regression (slow part, ``pytest -m slow``): the stored long runs reproduced.

- The shipped 10^4-trial enumerations (``multiscale/data/packings/N6/packings.json`` and
  ``N7``, made with seed 0, 10^4 trials, chunks of 200: ``studies/packings/N*/summary.json``)
  rerun and compared **bitwise**: every packing, and the summary's counts, phi, failures.
  About 10 min of CPU (2 workers).
- The stored studies (``studies/<name>.toml``) rerun once each: their table and CSV
  columns compared to 1e-9 relative with the full-precision copy that ``make_golden.py
  --full`` made on commit 8ccc04c (``data/studies/<name>.json``), and their
  ``summary.md`` with the stored ``studies/results/<name>/summary.md`` (which prints
  three digits: every number and word of its tables and verdicts, the timing line left
  out). The stored summaries that 8ccc04c itself does not reproduce are strict xfails
  (:data:`NOT_REPRODUCED_AT_BASE`). About 50 min of CPU (g_over_b 20, shear 16, bulk 13,
  single_disk 2; the 25-particle ring dominates).
"""

import json
from importlib.resources import files
from pathlib import Path

import pytest

from tests.regression import cases
from tests.regression.compare import assert_same, load_golden, summary_difference

ROOT = Path(__file__).resolve().parents[2]

pytestmark = pytest.mark.slow


@pytest.mark.parametrize("particles", sorted(cases.SLOW_ENUMERATIONS))
def test_stored_enumeration_is_reproduced_bitwise(tmp_path, particles):
    golden = load_golden(cases.DATA / "golden" / f"enumerate_N{particles}_10000.json")
    shipped = files("multiscale") / "data" / "packings" / f"N{particles}" / "packings.json"
    stored = json.loads(shipped.read_text(encoding="utf-8"))
    assert cases.canonical_sha256(stored) == golden["packings_sha256"], (
        f"the shipped N{particles} packings are not those of 8ccc04c")
    result = cases.collect_enumeration(list(cases.SLOW_ENUMERATIONS[particles]), tmp_path)
    assert_same(golden["summary"], result["summary"], rtol=0.0,
                what=f"{particles}-disk enumeration summary")
    assert_same(stored, result["packings"], rtol=0.0, what=f"{particles}-disk packings")


@pytest.fixture(scope="module")
def study_run(tmp_path_factory):
    """Each stored study rerun once per module: ``(result, output directory)``."""
    done = {}

    def get(name):
        if name not in done:
            out = tmp_path_factory.mktemp(f"study_{name}")
            done[name] = (cases.collect_study(ROOT / "studies" / f"{name}.toml", out), out)
        return done[name]

    return get


@pytest.mark.parametrize("name", cases.STUDY_FILES)
def test_stored_study_is_reproduced_to_1e9(study_run, name):
    """Table and CSV columns against the full-precision copy made on 8ccc04c."""
    result, _ = study_run(name)
    golden_path = cases.DATA / "studies" / f"{name}.json"
    if not golden_path.exists():
        pytest.fail(f"{golden_path} is missing: run make_golden.py --full on the reference "
                    "commit")
    assert_same(load_golden(golden_path), result, rtol=cases.RTOL, what=f"study {name}")


# Stored summaries that commit 8ccc04c itself does not reproduce (found by make_golden.py
# --full and by this test on 8ccc04c): the 25-particle configuration's shear ramps give
# other G than the stored ones (its B, and every other configuration, agree to the three
# printed digits; single_disk is reproduced). Commit 04419e9, which stored
# studies/results/, does not reproduce them either: rerun there, the 25-particle CSV files
# of the bulk study are bitwise those of 8ccc04c. So the stored rows are stale (the
# summaries say "Computed in 4.1 s" and the like: made from ramps cached by earlier
# code), not a change since. Strict xfails, so that the day they agree is noticed;
# regenerating studies/results/ from 8ccc04c would remove them.
NOT_REPRODUCED_AT_BASE = {
    "bulk": "25 particles: G/E 3.34e-05, -2.57e-05, 8.9e-05 stored; 8ccc04c (and 04419e9) "
            "give 4.6e-05, 5.02e-05, 3.16e-05 at P/E 2.86e-06, 8.57e-06, 1.71e-05",
    "g_over_b": "25 particles: G/E 7.44e-06, 3.57e-06, 6.2e-05 stored; 8ccc04c gives "
                "6.54e-06, 1.71e-06, 2.98e-05 at P/E 1.43e-06, 5.71e-06, 1.71e-05",
    "shear": "25 particles: G/E 7.44e-06, 3.57e-06, 6.2e-05 stored; 8ccc04c gives "
             "6.54e-06, 1.71e-06, 2.98e-05 (and the R^2 range 0.34-0.98 becomes 0.32-0.98)",
}


@pytest.mark.parametrize("name", [
    pytest.param(n, marks=pytest.mark.xfail(strict=True, reason=NOT_REPRODUCED_AT_BASE[n]))
    if n in NOT_REPRODUCED_AT_BASE else n for n in cases.STUDY_FILES])
def test_stored_study_summary_is_reproduced(study_run, name):
    """The rerun's summary.md prints every number and word of the stored one (three
    digits; the timing line left out)."""
    _, out = study_run(name)
    stored = ROOT / "studies" / "results" / name / "summary.md"
    found = summary_difference(stored.read_text(encoding="utf-8"),
                               (out / "summary.md").read_text(encoding="utf-8"))
    assert found is None, f"study {name} does not reproduce {stored}: {found}"
