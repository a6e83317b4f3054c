"""The trend function and the verdict on constructed data."""

import math

import numpy as np
import pytest

from multiscale.studies.trends import (
    POOR_FIT_R2,
    configuration_trends,
    trend,
    verdict,
)

P = [1e-6, 2e-6, 3e-6, 4e-6]


def test_a_falling_quantity():
    t = trend(P, [4.0, 3.0, 2.0, 1.0])
    assert (t.direction, t.monotone, t.falling_steps, t.rising_steps) == ("falls", True, 3, 0)
    assert t.slope == pytest.approx(-1e6, rel=1e-12) and t.sign_changes == 0
    assert t.spread == 3.0 and t.relative_spread == pytest.approx(3.0 / 2.5)


def test_a_rising_quantity_given_out_of_order():
    t = trend([3e-6, 1e-6, 2e-6], [3.0, 1.0, 2.0])
    assert t.direction == "rises" and t.monotone and t.slope == pytest.approx(1e6, rel=1e-12)


def test_a_quantity_that_changes_sign_is_mixed():
    t = trend(P, [1.0, -1.0, 2.0, -2.0])
    assert t.direction == "mixed" and not t.monotone
    assert (t.sign_changes, t.negative, t.rising_steps, t.falling_steps) == (3, 2, 1, 2)
    assert "3 sign changes" in t.describe() and "2 negative" in t.describe()


def test_the_spread_is_over_the_absolute_mean():
    t = trend(P[:2], [-1.0, -3.0])
    assert t.spread == 2.0 and t.relative_spread == 1.0  # over |mean| = 2, never -1
    assert math.isnan(trend(P[:2], [-1.0, 1.0]).relative_spread)  # zero mean: no ratio


def test_too_few_values_and_nan_are_undetermined():
    t = trend(P, [1.0, np.nan, np.nan, np.nan])
    assert t.direction == "undetermined" and t.n_points == 1 and math.isnan(t.slope)
    assert trend(P, [2.0, 2.0, 2.0, 2.0]).direction == "flat"


def _conf(name, g, b=(1.0, 1.1, 1.2, 1.3), r2=(0.99,) * 4, disk=None):
    g = np.asarray(g, dtype=float)
    return configuration_trends(name, P, g, b, g / np.asarray(b), r2, single_disk_mm=disk)


def test_the_main_job_of_the_readme_does_not_show_that_g_falls():
    # README, "The main job itself": G/E per pressure and the R^2 of the fits
    g = [6e-05, -5e-05, 5.7e-06, 1.5e-05, -0.00034]
    p = [2.9e-06, 5.7e-06, 8.6e-06, 1.3e-05, 1.7e-05]
    b = [0.16, 0.15, 0.14, 0.13, 0.049]
    c = configuration_trends("7 particles", p, g, b, np.divide(g, b),
                             [0.45, 0.40, 0.55, 0.78, 0.95])
    v = verdict([c])
    g_claim = v.claims[0]
    assert c.g.slope < 0  # the old summary's "falls" came from this sign alone
    assert g_claim.status == "not shown" and g_claim.shown_by == ()
    assert "not shown, 0 of 1" in g_claim.line() and "mixed" in g_claim.line()
    assert v.claims[1].status == "not shown"  # B falls
    assert v.claims[3].status == "not tested"  # no 45 mm single disk
    caveats = "\n".join(v.caveats)
    assert "G < 0 at P/E = 5.7e-06" in caveats and "1.7e-05" in caveats
    assert f"R^2 < {POOR_FIT_R2:g}" in caveats and "2.9e-06 (0.45)" in caveats
    assert all(line.startswith("caveat: 7 particles: ") for line in v.caveats)


def test_the_claims_on_constructed_configurations():
    falls = _conf("falls", [4.0, 3.0, 2.0, 1.0])
    negative = _conf("falls below zero", [2.0, 1.0, 0.0, -1.0])
    disk = _conf("one 45 mm disk", [1.0, 1.15, 1.0, 1.1], disk=45.0)  # G/B: up, down, up
    v = verdict([falls, negative, disk])
    g, b, gb, constant = v.claims
    assert g.shown_by == ("falls",) and g.status == "partly shown"
    assert [n for n, _ in g.not_shown_by] == ["falls below zero", "one 45 mm disk"]
    assert b.status == "shown"  # B rises at every step in all three
    assert gb.shown_by == ("falls",)
    assert constant.status == "shown" and constant.shown_by == ("one 45 mm disk",)
    assert falls.caveats == () and disk.caveats == ()
    assert any("G < 0" in c for c in negative.caveats)
    assert v.lines()[:4] == [claim.line() for claim in v.claims]


def test_a_negative_g_is_never_nearly_constant():
    disk = _conf("one 45 mm disk", [-1.0, -1.05, -0.98, -1.02], disk=45.0)
    claim = verdict([disk]).claims[3]
    assert claim.status == "not shown" and "4 negative" in claim.line()


def test_the_verdict_counts_the_realisations_and_judges_the_mean():
    from multiscale.studies.trends import ensemble_trends

    falls = _conf("a", [4.0, 3.0, 2.0, 1.0])
    bump = _conf("a", [4.0, 3.0, 3.5, 1.0])
    mean = _conf("a", [4.0, 3.0, 2.5, 1.0])  # the mean of the two G curves: falls
    bulk_only = _conf("a", [np.nan] * 4)
    conf = ensemble_trends("a", [falls, bump, bulk_only], n_shear=2, mean=mean)
    v = verdict([conf])
    g, b, gb, constant = v.claims
    assert g.status == "shown" and g.realisations("a") == (1, 2)  # over the sheared ones
    assert b.realisations("a") == (3, 3)  # B over every realisation
    assert constant.status == "not tested" and constant.realisations("a") == (0, 0)
    assert "shown (in the ensemble mean)" in g.line() and "(1 of 2 realisations)" in g.line()
    assert v.table_lines()[2] == "| a | yes (1/2) | yes (3/3) | yes (1/2) | - |"
    # one realisation: the lines of before the ensembles, word for word
    one = verdict([falls])
    assert one.claims[0].line() == ("G falls with P (G falls from each pressure to the next "
                                    "and stays > 0): shown, 1 of 1 configuration (yes: a)")
