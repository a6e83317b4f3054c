"""Hand estimates of B and G: closed forms, scalings, a linear frame, invalid input."""

import math

import numpy as np
import pytest

from multiscale.errors import ParameterError
from multiscale.geometry import Ring
from multiscale.ring.estimates import (
    estimates_table,
    hand_estimates,
    lobe_factor,
    pinned_beam_area,
    pinned_beam_stiffness,
    secant_stiffness,
)
from multiscale.ring.stiffness import Stiffness

RING = Ring()
SEVEN = [8.1] * 7


def _stiff(**kw):
    return Stiffness.default(**kw)


def test_hoop_outer_is_t_over_2r_for_prismatic_walls():
    est = hand_estimates(RING, _stiff())
    assert est.as_dict()["hoop_outer_over_e"] == pytest.approx(2.0 / (2 * 147.81), rel=1e-12)
    assert est.hoop_outer_rigid_radial == pytest.approx(est.hoop_outer * 102.46 / 147.81)


def test_neck_compliance_softens_the_hoop_as_a_series_spring():
    c = 1.39e-4
    est = hand_estimates(RING, _stiff(neck_compliance_mm_per_n=c))
    l_o = RING.bond_lengths[RING.n_cells]
    ea = l_o / (l_o / 70000.0 + 2 * c)
    assert est.hoop_outer == pytest.approx(ea / (2 * 147.81 * 10.0), rel=1e-12)


def test_hoop_both_closed_form_with_rigid_radial_walls():
    est = hand_estimates(RING, _stiff(wall_n_per_mm=None))
    # radial walls in series lower it below t (1 + r/R)/(2R) E, by less than 15 %
    bound = 3500.0 * 2.0 * (1 + 102.46 / 147.81) / (2 * 147.81)
    assert 0.85 * bound < est.hoop_both < bound


def test_pinned_beam_of_the_default_wall_by_hand():
    ei = _stiff().bending_rigidity_nmm2(2.0, 10.0)
    assert ei == pytest.approx(3500 * 10 * 8 / 12)  # 23333 N mm2
    # 48 * 23333.3 / 40^3 = 17.50 N/mm
    assert pinned_beam_stiffness(ei, 40.0) == pytest.approx(17.5, rel=1e-12)


def test_area_under_pinned_beam_is_the_integral_of_its_elastic_curve():
    force, ei, length = 3.0, 23333.3, 39.98
    x = np.linspace(0.0, length / 2, 20001)
    y = force * x * (3 * length**2 - 4 * x**2) / (48 * ei)
    area = 2 * np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(x))
    assert pinned_beam_area(force, ei, length) == pytest.approx(area, rel=1e-8)
    w = force * length**3 / (48 * ei)
    assert pinned_beam_area(force, ei, length) == pytest.approx(5 / 8 * w * length)


def test_lobe_factor_closed_forms():
    assert lobe_factor(1) == math.inf
    assert lobe_factor(2) == pytest.approx(24.0)
    assert lobe_factor(3) == pytest.approx(9.0)


def test_scalings():
    thin, thick = Ring(wall_thickness=1.5), Ring(wall_thickness=3.0)
    a = hand_estimates(thin, _stiff(wall_axial_rigidity_n=3500 * 1.5 * 10), SEVEN)
    b = hand_estimates(thick, _stiff(wall_axial_rigidity_n=3500 * 3.0 * 10), SEVEN)
    assert b.hoop_outer / a.hoop_outer == pytest.approx(2.0)
    ki = [e.stiffness_n_per_mm["inner_wall_bending"] for e in (a, b)]
    assert ki[1] / ki[0] == pytest.approx(8.0)  # t^3, the centre-lines are the same
    soft = hand_estimates(RING, _stiff(wall_youngs_modulus_mpa=1750.0), SEVEN)
    hard = hand_estimates(RING, _stiff(), SEVEN)
    assert hard.beam_outer / soft.beam_outer == pytest.approx(2.0)
    k1 = hand_estimates(RING, _stiff(k_pp_n_per_mm=1000.0, k_pb_n_per_mm=2000.0), SEVEN)
    k2 = hand_estimates(RING, _stiff(k_pp_n_per_mm=3000.0, k_pb_n_per_mm=6000.0), SEVEN)
    assert k2.contacts_series / k1.contacts_series == pytest.approx(3.0)


def test_secant_of_a_power_law_and_of_a_linear_spring():
    assert secant_stiffness(5000.0, 2.0) == pytest.approx(5000.0)
    k = secant_stiffness(5000.0, 2.5, force_n=10.0)
    delta = (10.0 / 5000.0) ** (1 / 1.5)
    assert 5000.0 * delta**1.5 == pytest.approx(10.0)
    assert k == pytest.approx(10.0 / delta)


def test_filled_ring_is_softer_than_the_empty_one_and_near_the_hoops():
    empty = hand_estimates(RING, _stiff())
    for fill in (SEVEN, [22.5]):
        filled = hand_estimates(RING, _stiff(), fill)
        assert filled.beam_outer < filled.ring_estimate < empty.ring_estimate
        assert 0.0 < filled.share < 1.0


def test_free_hinges_zero_shear_and_an_empty_ring_that_does_not_see_the_cord():
    est = hand_estimates(RING, _stiff(), k_theta=0.0)
    assert est.shear_estimate == 0.0
    assert est.ring_estimate == math.inf
    filled = hand_estimates(RING, _stiff(), SEVEN, k_theta=0.0)
    assert math.isfinite(filled.ring_estimate)
    g = hand_estimates(RING, _stiff(), k_theta=200.0).shear_estimate
    assert g == pytest.approx(math.sqrt(2) * 16 * 200.0 / (2 * 147.81**2 * 10.0))


def _frame_bulk_over_e(ring, k_theta, ea=70000.0):
    """B/E of the linear pin-jointed frame with corner springs under the cord."""
    x = ring.nodes
    n_dof = 2 * len(x)
    k = np.zeros((n_dof, n_dof))
    for i, j in ring.bonds:
        d = x[j] - x[i]
        length = np.hypot(*d)
        g = np.zeros(n_dof)
        g[2 * i:2 * i + 2], g[2 * j:2 * j + 2] = -d / length, d / length
        k += ea / length * np.outer(g, g)
    for _, i, p, q in ring.joints:
        g = np.zeros(n_dof)
        for v, node, sign in ((x[q] - x[i], q, 1), (x[p] - x[i], p, -1)):
            gv = sign * np.array([-v[1], v[0]]) / (v @ v)
            g[2 * node:2 * node + 2] += gv
            g[2 * i:2 * i + 2] -= gv
        k += k_theta * np.outer(g, g)
    n, n_out = ring.n_cells, ring.n_cells * ring.outer_segments
    f = np.zeros(n_dof)
    for node in range(n, n + n_out):
        f[2 * node:2 * node + 2] = -2 * np.sin(np.pi / n_out) * x[node] / np.hypot(*x[node])
    u = np.linalg.lstsq(k, f, rcond=None)[0]
    d_area = 0.0
    for c in range(n):
        a, b = x[c - 1], x[(c + 1) % n]
        d_area += 0.5 * ((b[1] - a[1]) * u[2 * c] + (a[0] - b[0]) * u[2 * c + 1])
    pressure = 1.0 / (ring.outer_radius * ring.height)
    return pressure / (-d_area / ring.cavity_area) / 3500.0


@pytest.mark.parametrize("k_theta", [20.0, 210.0])
def test_hinge_limited_empty_ring_matches_the_linear_frame(k_theta):
    est = hand_estimates(RING, _stiff(), k_theta=k_theta)
    frame = _frame_bulk_over_e(RING, k_theta)
    # the estimate puts the radial walls in series, the frame's bars are as stiff
    assert est.ring_estimate / 3500.0 == pytest.approx(frame, rel=0.2)


def test_table_flags_ratios_outside_a_factor_two():
    est = hand_estimates(RING, _stiff(), SEVEN)
    rows = estimates_table(est, {"B_over_E": 6.9e-3})
    assert {r["modulus"] for r in rows} == {"B"}
    best = next(r for r in rows if r["name"] == "ring_estimate")
    assert best["ratio"] == pytest.approx(6.9e-3 / best["estimate_over_e"])
    assert best["flag"] == ""
    beam = next(r for r in rows if r["name"] == "beam_outer")
    assert beam["flag"].startswith("explain:")
    with pytest.raises(ParameterError, match="B_over_E"):
        estimates_table(est, {"B": 1.0})


@pytest.mark.parametrize("kwargs, match", [
    ({"disk_radii_mm": [-1.0]}, "> 0 mm"),
    ({"disk_radii_mm": [45.0]}, "radii, not diameters"),
    ({"disk_radii_mm": [8.0, 8.0], "disk_cells": [0]}, "one cell per disk"),
    ({"disk_radii_mm": [8.0], "disk_cells": [16]}, "0..15"),
    ({"k_theta": -1.0}, ">= 0"),
])
def test_invalid_input_raises_with_the_value_and_the_fix(kwargs, match):
    with pytest.raises(ParameterError, match=match):
        hand_estimates(RING, _stiff(), **kwargs)


def test_wrong_types_raise():
    with pytest.raises(ParameterError, match="Stiffness.default"):
        hand_estimates(RING, {"k_pp": 1.0})
