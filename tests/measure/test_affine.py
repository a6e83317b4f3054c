"""Affine shear strain of the cavity: the paper's strain for a circle, any start, rotations,
signs, noise, bad input."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from multiscale.errors import ParameterError
from multiscale.geometry import Ring
from multiscale.measure import (
    affine_fit,
    affine_shear_strain,
    fit_ellipse,
    shear_strain,
    signed_shear_strain,
)


def _rotation(angle):
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s], [s, c]])


def _ellipse(a, b, angle, n=16):
    t = 2 * math.pi * np.arange(n) / n
    return np.stack([a * np.cos(t), b * np.sin(t)], axis=1) @ _rotation(angle).T


def _simple_shear(g):
    return np.array([[1.0, g], [0.0, 1.0]])


@settings(max_examples=40, deadline=None)
@given(g=st.floats(-1.0, 1.0), turn=st.floats(-math.pi, math.pi),
       shift=st.tuples(st.floats(-50, 50), st.floats(-50, 50)))
def test_a_sheared_circle_gives_the_papers_strain(g, turn, shift):
    """Cavity of the ring (16 nodes), simple shear then a rigid turn and shift:
    gamma = |gamma_s|/sqrt 2 = (a - b)/(sqrt 2 r0), for any size of shear and turn."""
    ring = Ring()
    x0 = ring.nodes[: ring.n_cells]
    x1 = x0 @ (_rotation(turn) @ _simple_shear(g)).T + np.array(shift)
    gamma = affine_shear_strain([x0, x1])
    assert gamma[0] == 0.0
    assert gamma[1] == pytest.approx(abs(g) / math.sqrt(2), abs=1e-12)
    fit = fit_ellipse(x1)
    paper = shear_strain(fit.semi_major, fit.semi_minor, ring.inner_radius)
    assert gamma[1] == pytest.approx(float(paper), abs=1e-8)


@settings(max_examples=40, deadline=None)
@given(g=st.floats(0.0, 0.5), ratio=st.floats(0.6, 1.0), axis=st.floats(-1.5, 1.5),
       turn=st.floats(-0.8, 0.8))
def test_an_elliptical_start_sheared_affinely(g, ratio, axis, turn):
    """The strain does not depend on the shape at the start: an ellipse (a pre-compressed
    cavity) sheared by gamma_s and turned gives gamma_s/sqrt 2, where the difference of
    the fitted ellipses' axes does not."""
    x0 = _ellipse(100.0, 100.0 * ratio, axis)
    x1 = x0 @ (_rotation(turn) @ _simple_shear(g)).T
    assert affine_shear_strain([x0, x1])[1] == pytest.approx(g / math.sqrt(2), abs=1e-12)


def test_the_axes_difference_fails_on_an_elliptical_start():
    """Why the ellipse is not used after a bulk ramp: a start with a - b = 4 mm,
    sheared by gamma_s = 0.02 and turned by 30 degrees (as the ring does about its fixed
    cell), changes a - b by much less than r0 gamma_s, while the affine strain is exact."""
    r0 = 100.0
    x0 = _ellipse(r0 + 2.0, r0 - 2.0, 0.3)
    x1 = x0 @ (_rotation(math.radians(30)) @ _simple_shear(0.02)).T
    f0, f1 = fit_ellipse(x0), fit_ellipse(x1)
    from_axes = ((f1.semi_major - f1.semi_minor) - (f0.semi_major - f0.semi_minor)) \
        / (math.sqrt(2) * r0)
    exact = 0.02 / math.sqrt(2)
    assert abs(from_axes - exact) > 0.3 * exact
    assert affine_shear_strain([x0, x1])[1] == pytest.approx(exact, abs=1e-12)


def test_a_rigid_turn_is_no_strain():
    x0 = _ellipse(120.0, 80.0, 0.2)
    for angle in (0.01, 0.5, 2.0, math.pi):
        assert affine_shear_strain([x0, x0 @ _rotation(angle).T + 3.0])[1] < 1e-12


def test_pure_shear_and_dilation():
    x0 = _ellipse(100.0, 100.0, 0.0)
    eps = 0.03
    x1 = x0 @ np.diag([1 + eps, 1 - eps]).T
    assert affine_shear_strain([x0, x1])[1] == pytest.approx(math.sqrt(2) * eps, abs=1e-12)
    # a uniform shrink (bulk compression) has no shear
    assert affine_shear_strain([x0, 0.97 * x0])[1] < 1e-14


def test_the_signed_strain_shows_a_reversal():
    """Shear forward then back past the start: the norm rises again, the signed strain
    goes negative."""
    x0 = _ellipse(110.0, 90.0, 0.4)
    shears = [0.0, 0.01, 0.02, 0.01, 0.0, -0.01]
    states = [x0 @ _simple_shear(g).T for g in shears]
    norm = affine_shear_strain(states)
    signed, direction = signed_shear_strain(states)
    assert np.allclose(norm, np.abs(shears) / math.sqrt(2), atol=1e-12)
    # the principal axes of U turn by about g/4 with the shear (45 degrees - g/4), so the
    # component along the first step's direction is g/sqrt 2 up to cos(2 dtheta) ~ 1 - g^2/8
    assert np.allclose(signed, np.array(shears) / math.sqrt(2), rtol=0, atol=1e-6)
    assert signed[-1] < -0.007 and norm[-1] > 0.007
    assert np.allclose(direction, np.array([[0, 1], [1, 0]]) / math.sqrt(2), atol=0.01 / 2)
    # along a given direction: simple shear has no first-order component along pure shear
    # (U - I = [[-g^2/8, g/2], [g/2, 3 g^2/8]] + O(g^3), so (e_xx - e_yy)/sqrt 2 = -g^2/(2 sqrt 2))
    given_dir, _ = signed_shear_strain(states, direction=np.diag([1.0, -1.0]))
    assert np.allclose(given_dir, -np.array(shears) ** 2 / (2 * math.sqrt(2)), atol=1e-8)


def test_the_fit_is_least_squares_with_noise():
    rng = np.random.default_rng(3)
    x0 = _ellipse(100.0, 95.0, 0.0, n=400)
    f_true = _rotation(0.2) @ _simple_shear(0.05)
    x1 = x0 @ f_true.T + np.array([5.0, -2.0]) + rng.normal(scale=0.01, size=x0.shape)
    f, c = affine_fit(x0, x1)
    # error of F ~ s / (sqrt(n) r): 0.01 / (20 * 100)
    assert np.abs(f - f_true).max() < 5 * 0.01 / (20 * 100) * 10
    assert np.allclose(c, [5.0, -2.0], atol=5e-3)


def test_bad_input():
    x0 = _ellipse(100.0, 90.0, 0.0)
    with pytest.raises(ParameterError, match="same"):
        affine_fit(x0, x0[:-1])
    with pytest.raises(ParameterError, match="at least 3"):
        affine_fit(x0[:2], x0[:2])
    line = np.stack([np.arange(5.0), 2 * np.arange(5.0)], axis=1)
    with pytest.raises(ParameterError, match="collinear"):
        affine_fit(line, line)
    with pytest.raises(ParameterError, match="finite"):
        affine_fit(np.full((4, 2), np.nan), x0[:4])
    assert np.all(signed_shear_strain([x0, x0])[0] == 0.0)
