"""Regression (slow part, ``pytest -m slow``): the stored long runs reproduced.

- The shipped 10^4-trial enumerations (``multiscale/data/packings/N6/packings.json`` and
  ``N7``, made with seed 0, 10^4 trials, chunks of 200: ``studies/packings/N*/summary.json``)
  rerun and compared **bitwise**: every packing, and the summary's counts, phi, failures.
  About 10 min of CPU.
- The stored studies (``studies/<name>.toml``) rerun: their table and CSV columns
  compared to 1e-9 relative with the full-precision copy that ``make_golden.py --full``
  made on commit 8ccc04c (``data/studies/<name>.json``), and their ``summary.md`` with
  the stored ``studies/results/<name>/summary.md`` (which prints three digits: every
  number and word of its tables and verdicts, the timing line left out). About 15 min
  of CPU.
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


@pytest.mark.parametrize("name", cases.STUDY_FILES)
def test_stored_study_is_reproduced(tmp_path, name):
    result = cases.collect_study(ROOT / "studies" / f"{name}.toml", tmp_path)
    golden_path = cases.DATA / "studies" / f"{name}.json"
    if not golden_path.exists():
        pytest.fail(f"{golden_path} is missing: run make_golden.py --full on the reference "
                    "commit")
    assert_same(load_golden(golden_path), result, rtol=cases.RTOL, what=f"study {name}")
    stored = ROOT / "studies" / "results" / name / "summary.md"
    found = summary_difference(stored.read_text(encoding="utf-8"),
                               (tmp_path / "summary.md").read_text(encoding="utf-8"))
    assert found is None, f"study {name} does not reproduce {stored}: {found}"
