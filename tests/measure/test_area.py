"""Cavity area and area strain: closed forms for polygons, orientation, stacks, errors."""

import math

import numpy as np
import pytest

from multiscale.errors import ParameterError
from multiscale.geometry import Ring
from multiscale.measure import area_strain, cavity_area


def test_square_area_is_independent_of_orientation():
    square = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]])
    assert cavity_area(square) == pytest.approx(4.0)
    assert cavity_area(square[::-1]) == pytest.approx(4.0)


def test_inner_nodes_of_the_ring_give_the_regular_polygon_area():
    ring = Ring()
    n, r = ring.n_cells, ring.inner_radius
    expected = 0.5 * n * r**2 * math.sin(2 * math.pi / n)
    assert cavity_area(ring.nodes, loop=range(n)) == pytest.approx(expected, rel=1e-12)


def test_a_stack_of_configurations_gives_one_area_each():
    square = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    stack = np.stack([square * s for s in (1.0, 2.0, 3.0)])
    np.testing.assert_allclose(cavity_area(stack), [1.0, 4.0, 9.0])


def test_area_strain_of_uniform_shrink_is_one_minus_scale_squared():
    s = np.linspace(1.0, 0.8, 5)
    a0 = 7.0
    np.testing.assert_allclose(area_strain(a0, a0 * s**2), 1.0 - s**2, atol=1e-15)
    assert area_strain(a0, a0) == 0.0
    assert isinstance(area_strain(a0, 3.5), float)


@pytest.mark.parametrize(
    "nodes, loop",
    [
        (np.zeros((2, 2)), None),
        ([[0.0, 0.0], [1.0, np.nan], [0.0, 1.0]], None),
        ([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]], None),
        ([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]], [0, 1, 5]),
        (np.zeros((3, 3)), None),
    ],
)
def test_bad_cavities_raise(nodes, loop):
    with pytest.raises(ParameterError):
        cavity_area(nodes, loop)


@pytest.mark.parametrize("a0", [0.0, -1.0, math.nan, math.inf])
def test_bad_reference_area_raises(a0):
    with pytest.raises(ParameterError, match="a0"):
        area_strain(a0, 1.0)
