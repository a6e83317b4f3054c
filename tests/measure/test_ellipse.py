"""Ellipse fit: exact recovery, 1/sqrt(n) noise, sheared circles, distances, bad input."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from multiscale.errors import ParameterError
from multiscale.geometry import Ring
from multiscale.measure import fit_ellipse, shear_strain


def _rotation(angle):
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s], [s, c]])


def _ellipse_points(centre, a, b, angle, t):
    local = np.stack([a * np.cos(t), b * np.sin(t)], axis=1)
    return np.asarray(centre) + local @ _rotation(angle).T


def _angle_difference(x, y):
    """Difference of two axis directions, modulo pi."""
    return abs((x - y + math.pi / 2) % math.pi - math.pi / 2)


def _circle(r0, n):
    phi = 2 * math.pi * np.arange(n) / n
    return r0 * np.stack([np.cos(phi), np.sin(phi)], axis=1)


@settings(max_examples=60, deadline=None)
@given(
    cx=st.floats(-200, 200), cy=st.floats(-200, 200), a=st.floats(1.0, 300.0),
    ratio=st.floats(0.2, 0.95), angle=st.floats(-math.pi / 2, math.pi / 2, exclude_max=True),
    n=st.integers(5, 80), phase=st.floats(0, 2 * math.pi), refine=st.booleans(),
    jitter=st.floats(0.0, 0.4),
)
def test_points_on_an_ellipse_give_it_back(cx, cy, a, ratio, angle, n, phase, refine, jitter):
    k = np.arange(n)
    t = phase + 2 * math.pi * (k + jitter * np.sin(3.7 * k)) / n
    b = ratio * a
    fit = fit_ellipse(_ellipse_points([cx, cy], a, b, angle, t), refine=refine)
    np.testing.assert_allclose(fit.centre, [cx, cy], atol=1e-7 * a)
    assert fit.semi_major == pytest.approx(a, rel=1e-7)
    assert fit.semi_minor == pytest.approx(b, rel=1e-7)
    assert _angle_difference(fit.angle, angle) < 1e-6
    assert -math.pi / 2 <= fit.angle < math.pi / 2
    assert fit.rms_residual < 1e-7 * a
    assert fit.n_points == n


def test_circle_gives_equal_axes():
    fit = fit_ellipse(_circle(5.0, 12) + [1.0, 2.0])
    assert fit.semi_major == pytest.approx(5.0, rel=1e-12)
    assert fit.semi_minor == pytest.approx(5.0, rel=1e-12)


def test_noise_errors_shrink_like_one_over_sqrt_n():
    rng = np.random.default_rng(20230917)
    centre, a, b, angle, noise = np.array([3.0, -1.0]), 100.0, 70.0, 0.4, 1.0
    sizes = np.array([40, 160, 640, 2560])
    errors, residuals = [], []
    for n in sizes:
        sq = []
        for _ in range(12):
            t = rng.uniform(0, 2 * math.pi, n)
            pts = _ellipse_points(centre, a, b, angle, t) + rng.normal(0, noise, (n, 2))
            fit = fit_ellipse(pts)
            sq.append([*(fit.centre - centre), fit.semi_major - a, fit.semi_minor - b])
            residuals.append((n, fit.rms_residual))
        errors.append(np.sqrt(np.mean(np.square(sq), axis=0)))
    errors = np.array(errors)  # (sizes, 4): rms errors of cx, cy, a, b
    for column in errors.T:
        slope = np.polyfit(np.log(sizes), np.log(column), 1)[0]
        assert -0.75 < slope < -0.3, (slope, column)
    # the residual estimates the noise (orthogonal distance ~ N(0, noise) for noise << b)
    big = [r for n, r in residuals if n == sizes[-1]]
    assert np.mean(big) == pytest.approx(noise, rel=0.05)


@settings(max_examples=40, deadline=None)
@given(gamma_s=st.floats(0.0, 5.0), rotation=st.floats(-math.pi, math.pi))
def test_sheared_circle_gives_the_simple_shear_over_sqrt2(gamma_s, rotation):
    ring = Ring()
    r0 = ring.inner_radius
    cavity = ring.nodes[: ring.n_cells]
    deformation = _rotation(rotation) @ np.array([[1.0, gamma_s], [0.0, 1.0]])
    fit = fit_ellipse(cavity @ deformation.T)
    # principal stretches sqrt(1 + g^2/4) +- g/2: a - b = r0 g exactly
    stretch = math.sqrt(1 + gamma_s**2 / 4)
    assert fit.semi_major == pytest.approx(r0 * (stretch + gamma_s / 2), rel=1e-9)
    assert fit.semi_minor == pytest.approx(r0 * (stretch - gamma_s / 2), rel=1e-9)
    gamma = shear_strain(fit.semi_major, fit.semi_minor, r0)
    assert gamma == pytest.approx(gamma_s / math.sqrt(2), rel=1e-8, abs=1e-12)


@pytest.mark.parametrize("eps", [1e-3, 0.05, 0.3])
def test_pure_shear_gives_sqrt2_eps(eps):
    r0 = 50.0
    fit = fit_ellipse(_circle(r0, 16) @ np.diag([1 + eps, 1 - eps]))
    assert fit.semi_major - fit.semi_minor == pytest.approx(2 * r0 * eps, rel=1e-9)
    assert shear_strain(fit.semi_major, fit.semi_minor, r0) == pytest.approx(
        math.sqrt(2) * eps, rel=1e-9)


def test_small_deformation_gives_the_deviatoric_strain_norm():
    rng = np.random.default_rng(3)
    r0 = 20.0
    for _ in range(10):
        h = 1e-4 * rng.normal(size=(2, 2))
        fit = fit_ellipse(_circle(r0, 16) @ (np.eye(2) + h).T)
        eps = 0.5 * (h + h.T)
        dev = eps - 0.5 * np.trace(eps) * np.eye(2)
        gamma = shear_strain(fit.semi_major, fit.semi_minor, r0)
        assert gamma == pytest.approx(np.linalg.norm(dev), rel=1e-3)


def test_signed_distances_match_a_dense_sampling():
    fit = fit_ellipse(_ellipse_points([1.0, 2.0], 4.0, 1.5, 0.3, np.linspace(0, 6, 20)))
    rng = np.random.default_rng(5)
    pts = rng.uniform(-6, 8, size=(40, 2))
    dense = fit.points(200_000)
    brute = np.min(np.linalg.norm(pts[:, None] - dense[None], axis=2), axis=1)
    d = fit.distances(pts)
    np.testing.assert_allclose(np.abs(d), brute, atol=1e-6)
    local = (pts - fit.centre) @ _rotation(fit.angle)
    inside = (local[:, 0] / fit.semi_major) ** 2 + (local[:, 1] / fit.semi_minor) ** 2 < 1
    assert np.all((d < 0) == inside)


def test_an_arc_of_a_hyperbola_still_gets_an_ellipse_with_its_residual():
    # the direct fit always returns an ellipse; the residual says how good it is
    x = np.linspace(1, 3, 9)
    fit = fit_ellipse(np.stack([x, 1 / x], axis=1))
    assert 0 < fit.rms_residual < 1e-2
    assert fit.semi_minor < fit.semi_major


def test_result_is_frozen_and_serialisable():
    fit = fit_ellipse(_circle(3.0, 8))
    with pytest.raises(AttributeError):
        fit.semi_major = 1.0
    with pytest.raises(ValueError):
        fit.centre[0] = 1.0
    assert set(fit.to_dict()) == {"centre", "semi_major", "semi_minor", "angle",
                                  "rms_residual", "n_points"}


@pytest.mark.parametrize(
    "points, match",
    [
        (_circle(1.0, 4), "at least 5 distinct"),
        (np.vstack([_circle(1.0, 4), _circle(1.0, 4)]), "at least 5 distinct"),
        (np.vstack([_circle(1.0, 6), [[np.nan, 0.0]]]), "finite"),
        (np.stack([np.arange(8.0), 2 * np.arange(8.0) + 1], axis=1), "collinear"),
        (np.stack([np.linspace(-1, 1, 9), np.linspace(-1, 1, 9) ** 2], axis=1), "no ellipse"),
        (np.zeros((6, 3)), "shape"),
    ],
)
def test_bad_points_raise(points, match):
    with pytest.raises(ParameterError, match=match):
        fit_ellipse(points)


def test_distance_gradient_follows_from_the_foot_point():
    # envelope theorem: d(distance)/d(parameters) = -n . d(foot)/d(parameters)
    from multiscale.measure.ellipse import _signed_distances

    pts = np.random.default_rng(0).uniform(-5, 5, (30, 2))
    p = np.array([0.3, -0.2, 4.0, 1.5, 0.4])

    def distances(q):
        return _signed_distances(pts, q[:2], q[2], q[3], q[4])[0]

    numeric = np.stack([(distances(p + h) - distances(p - h)) / 2e-6 for h in 1e-6 * np.eye(5)],
                       axis=1)
    np.testing.assert_allclose(_signed_distances(pts, p[:2], *p[2:])[1], numeric, atol=1e-7)
