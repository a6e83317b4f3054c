"""Local slope, bulk and shear moduli: exactness, convergence order, force window, errors."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from multiscale.errors import ParameterError
from multiscale.measure import (
    bulk_modulus,
    g_over_b,
    local_slope,
    normalised,
    shear_modulus,
    shear_strain,
    shear_stress,
)


@st.composite
def uneven_grids(draw):
    n = draw(st.integers(3, 40))
    steps = draw(st.lists(st.floats(0.01, 1.0), min_size=n - 1, max_size=n - 1))
    start = draw(st.floats(-10, 10))
    return start + np.concatenate([[0.0], np.cumsum(steps)])


@settings(max_examples=80, deadline=None)
@given(x=uneven_grids(), slope=st.floats(-1e3, 1e3), offset=st.floats(-1e3, 1e3),
       degree=st.sampled_from([1, 2]), data=st.data())
def test_local_slope_is_exact_on_a_line(x, slope, offset, degree, data):
    window = data.draw(st.integers(degree + 1, len(x)))
    result = local_slope(x, slope * x + offset, window=window, degree=degree)
    np.testing.assert_allclose(result, slope, rtol=1e-9, atol=1e-9 * (1 + abs(offset)))


@settings(max_examples=40, deadline=None)
@given(x=uneven_grids(), c=st.floats(-10, 10), window=st.integers(3, 9))
def test_degree_two_is_exact_on_a_parabola_even_at_the_ends(x, c, window):
    window = min(window, len(x))
    result = local_slope(x, c * x**2 + 3 * x - 1, window=window)
    np.testing.assert_allclose(result, 2 * c * x + 3, rtol=1e-8, atol=1e-8)


def _alternating_grid(n):
    """Uneven everywhere: steps alternate h/2 and 3h/2 on [0, 1]."""
    h = 1.0 / n
    return np.cumsum(np.r_[0.0, np.tile([0.5 * h, 1.5 * h], n // 2)])


def _max_error(n, degree, window=5):
    x = _alternating_grid(n)
    return np.abs(local_slope(x, np.sin(3 * x), window=window, degree=degree)
                  - 3 * np.cos(3 * x)).max()


def _order(degree, window=5):
    errors = [_max_error(n, degree, window) for n in (40, 80, 160, 320)]
    return np.log2(np.array(errors[:-1]) / errors[1:])


@pytest.mark.parametrize("window", [3, 5, 7])
def test_local_slope_converges_at_second_order_on_an_uneven_grid(window):
    orders = _order(degree=2, window=window)
    assert np.all(orders > 1.8), orders


def test_a_straight_line_fit_is_only_first_order_on_an_uneven_grid():
    # the reason for the default degree 2 (see local_slope's docstring)
    orders = _order(degree=1)
    assert np.all(orders < 1.5) and 0.8 < orders[-1] < 1.2, orders
    assert _max_error(320, degree=1) > 10 * _max_error(320, degree=2)


def test_degrees_agree_inside_an_even_grid():
    x = np.linspace(0, 2, 21)
    y = np.exp(x)
    one, two = local_slope(x, y, 5, degree=1), local_slope(x, y, 5, degree=2)
    np.testing.assert_allclose(one[2:-2], two[2:-2], rtol=1e-12)


@pytest.mark.parametrize(
    "x, y, window, degree, match",
    [
        ([0, 1, 2], [0, 1, 2], 5, 2, "at least 5 points"),
        ([0, 1, 2, 3], [0, 1, 2, 3], 2, 2, "window"),
        ([0, 1, 2, 3], [0, 1, 2, 3], 3, 3, "degree"),
        ([0, 1, 1, 1, 1, 2], [0, 1, 2, 3, 4, 5], 3, 2, "distinct"),
        ([0, 1, np.nan, 3], [0, 1, 2, 3], 3, 1, "finite"),
        ([0, 1, 2, 3], [0, 1, 2], 3, 1, "lengths"),
    ],
)
def test_local_slope_rejects_bad_input(x, y, window, degree, match):
    with pytest.raises(ParameterError, match=match):
        local_slope(x, y, window=window, degree=degree)


def test_bulk_modulus_of_a_quadratic_ramp():
    gamma = np.sort(np.random.default_rng(1).uniform(0, 0.05, 30))
    b0, c = 2.0, 40.0
    curve = bulk_modulus(b0 * gamma + c * gamma**2, gamma)
    np.testing.assert_allclose(curve.modulus, b0 + 2 * c * gamma, rtol=1e-9)
    p = 0.5 * (curve.pressure[3] + curve.pressure[4])
    assert curve.at(p) == pytest.approx(0.5 * (curve.modulus[3] + curve.modulus[4]))
    with pytest.raises(ParameterError, match="outside the ramp"):
        curve.at(curve.pressure[-1] + 1.0)
    assert curve.to_dict()["window"] == 5


def test_normalised_and_g_over_b():
    assert normalised(35.0, 3500.0) == pytest.approx(0.01)
    np.testing.assert_allclose(normalised([3.5, 7.0], 3500.0), [1e-3, 2e-3])
    np.testing.assert_allclose(g_over_b([1.0, 2.0], [4.0, 4.0]), [0.25, 0.5])
    with pytest.raises(ParameterError, match="youngs_modulus"):
        normalised(1.0, 0.0)
    with pytest.raises(ParameterError, match="> 0"):
        g_over_b(1.0, 0.0)


def test_shear_strain_and_stress_by_hand():
    assert shear_strain(105.0, 100.0, 102.46) == pytest.approx(5.0 / (math.sqrt(2) * 102.46))
    np.testing.assert_allclose(shear_strain([1.0, 2.0], [1.0, 1.0], 1.0), [0.0, 1 / math.sqrt(2)])
    assert shear_stress(10.0, 147.81, 10.0) == pytest.approx(10.0 / (2 * 147.81 * 10.0))
    with pytest.raises(ParameterError, match="a >= b > 0"):
        shear_strain(1.0, 2.0, 1.0)
    with pytest.raises(ParameterError, match="r0"):
        shear_strain(2.0, 1.0, -1.0)
    with pytest.raises(ParameterError, match="height_mm"):
        shear_stress(1.0, 147.81, 0.0)


def _shear_ramp(g_true=3.0, intercept=-0.01, noise=0.0, seed=0):
    """Soft start below 2 N, linear G between, softer again above 10 N."""
    rng = np.random.default_rng(seed)
    force = np.linspace(0.0, 14.0, 57)
    area = 2 * 147.81 * 10.0
    stress = force / area
    # strain from the piecewise law: soft (G/20) up to 2 N, G to 10 N, G/3 beyond
    s2, s10 = 2.0 / area, 10.0 / area
    strain_2 = (s2 - intercept) / g_true
    strain = np.where(force < 2.0, strain_2 - (s2 - stress) / (g_true / 20),
                      (stress - intercept) / g_true)
    strain = np.where(force > 10.0, (s10 - intercept) / g_true + (stress - s10) / (g_true / 3),
                      strain)
    return force, strain + noise * rng.normal(size=force.size), stress


def test_shear_modulus_recovers_the_slope_in_the_force_window():
    force, strain, stress = _shear_ramp()
    fit = shear_modulus(force, strain, stress)
    assert fit.modulus == pytest.approx(3.0, rel=1e-9)
    assert fit.intercept == pytest.approx(-0.01, abs=1e-10)
    assert fit.r_squared == pytest.approx(1.0)
    assert fit.residual_rms < 1e-12
    np.testing.assert_array_equal(fit.selected, (force >= 2.0) & (force <= 10.0))
    assert fit.n_points == 33
    assert fit.force_window == (2.0, 10.0)
    assert fit.force_range == (2.0, 10.0)
    # a window that reaches into the soft parts gives a different, wrong slope
    assert shear_modulus(force, strain, stress, f_min=0.0, f_max=14.0).modulus < 2.0


def test_shear_modulus_with_noise_is_close():
    force, strain, stress = _shear_ramp(noise=2e-6, seed=4)
    fit = shear_modulus(force, strain, stress, f_min=2.0, f_max=10.0)
    assert fit.modulus == pytest.approx(3.0, rel=0.05)
    assert 0.95 < fit.r_squared < 1.0


def test_shear_modulus_needs_two_points_in_the_window():
    force, strain, stress = _shear_ramp()
    with pytest.raises(ParameterError, match=r"1 point\(s\) with force in \[2.1, 2.3\] N"):
        shear_modulus(force, strain, stress, f_min=2.1, f_max=2.3)
    with pytest.raises(ParameterError, match="f_min < f_max"):
        shear_modulus(force, strain, stress, f_min=10.0, f_max=2.0)
    with pytest.raises(ParameterError, match="strain"):
        shear_modulus([3.0, 4.0], [0.1, 0.1], [1.0, 2.0])
