"""The golden comparison: names the first difference, ignores new fields, has the
tolerances it documents."""

import math

import pytest

from tests.regression.cases import canonical_sha256, golden_view
from tests.regression.compare import (
    assert_same,
    first_difference,
    read_csv_columns,
    summary_difference,
)

GOLDEN = {"summary": {"unique": 3, "phi": [0.69, 0.68]},
          "steps": [{"strain": 0.0, "B_over_E": 0.16, "rearranged": False},
                    {"strain": 0.05, "B_over_E": 0.14, "rearranged": True}]}


def test_equal_and_extra_fields_pass():
    actual = {"summary": {"unique": 3, "phi": [0.69, 0.68], "seconds": 4.2},
              "steps": [dict(s, new_field=1.0) for s in GOLDEN["steps"]], "more": []}
    assert first_difference(GOLDEN, actual) is None


def test_a_changed_number_is_named_with_both_values():
    actual = {**GOLDEN, "summary": {"unique": 3, "phi": [0.69, 0.6800000000000002]}}
    found = first_difference(GOLDEN, actual)
    assert found.startswith("$.summary.phi[1]: golden 0.68 != actual 0.6800000000000002")
    assert first_difference(GOLDEN, actual, rtol=1e-9) is None


def test_missing_key_wrong_length_and_changed_flag_fail():
    steps = [dict(s) for s in GOLDEN["steps"]]
    del steps[1]["B_over_E"]
    assert "key 'B_over_E' missing" in first_difference(GOLDEN, {**GOLDEN, "steps": steps})
    assert "golden has 2 items, actual 1" in first_difference(
        GOLDEN, {**GOLDEN, "steps": GOLDEN["steps"][:1]})
    flipped = [GOLDEN["steps"][0], dict(GOLDEN["steps"][1], rearranged=False)]
    assert "$.steps[1].rearranged" in first_difference(GOLDEN, {**GOLDEN, "steps": flipped})
    with pytest.raises(AssertionError, match=r"\$\.summary\.unique"):
        assert_same(GOLDEN, {**GOLDEN, "summary": {"unique": 4, "phi": [0.69, 0.68]}})


def test_relative_tolerance_and_round_off_floor():
    g = {"x": [0.05, 1e-3, -8e-17]}
    assert first_difference(g, {"x": [0.05 * (1 + 5e-10), 1e-3, 3e-17]}, rtol=1e-9) is None
    assert "$.x[0]" in first_difference(g, {"x": [0.05 * (1 + 2e-9), 1e-3, -8e-17]},
                                        rtol=1e-9)
    # 1e-3 in a column of 0.05 is not round-off: compared relatively
    assert "$.x[1]" in first_difference(g, {"x": [0.05, 1e-3 * (1 + 2e-9), -8e-17]},
                                        rtol=1e-9)
    # a lone number has no column: purely relative, even near zero
    assert first_difference({"y": 1e-20}, {"y": 2e-20}, rtol=1e-9) is not None
    assert first_difference({"y": math.nan}, {"y": math.nan}) is None
    assert first_difference({"n": 3}, {"n": 3.0}) is None


def test_golden_view_drops_timing_and_model_inputs():
    tree = {"seconds": 1.0, "model": {"ring": {"n_cells": 16}, "fill": {"kind": "disk"},
                                      "n_disks": 16, "stiffness": {"k": 2.0, "source": "x"}},
            "steps": [{"workers": 2, "p": 0.1}]}
    assert golden_view(tree) == {"model": {"n_disks": 16, "stiffness": {"k": 2.0}},
                                 "steps": [{"p": 0.1}]}
    assert canonical_sha256({"a": 1, "b": [0.1]}) == canonical_sha256({"b": [0.1], "a": 1})
    assert canonical_sha256({"a": 0.1}) != canonical_sha256({"a": math.nextafter(0.1, 1.0)})


def test_csv_columns_keep_exact_numbers_and_text(tmp_path):
    path = tmp_path / "t.csv"
    path.write_text("case,force_N,n\ndisk-disk,0.1,3\ndisk-wall,1e-17,4\n")
    assert read_csv_columns(path) == {"case": ["disk-disk", "disk-wall"],
                                      "force_N": [0.1, 1e-17], "n": [3, 4]}


SUMMARY = """# Fig. 5

Computed in 4.1 s. Pressures over E.

| configuration | P/E | G/B |
|---|---|---|
| one 44 mm disk | 2.86e-06 | 0.00228 |

- G falls with P: 2 of 3 configurations (yes: a, b; no: c).
"""


def test_summary_skips_timing_and_names_the_changed_line():
    assert summary_difference(SUMMARY, SUMMARY.replace("4.1 s", "900.0 s")) is None
    found = summary_difference(SUMMARY, SUMMARY.replace("0.00228", "0.00229"))
    assert "0.00228" in found and "0.00229" in found
    assert summary_difference(SUMMARY, SUMMARY.replace("2 of 3", "1 of 3")) is not None
    assert summary_difference(SUMMARY, SUMMARY.replace("- G falls", "")) is not None
