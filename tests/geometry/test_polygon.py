"""Convex polygons and cells: closed forms for areas, offsets and inscribed circles."""

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from scipy.spatial import ConvexHull, QhullError

from multiscale import Cell, ConvexPolygon, GeometryError

SQUARE = [[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]]


def test_square_measures():
    p = ConvexPolygon.from_vertices(SQUARE)
    assert p.area == pytest.approx(100.0)
    assert p.perimeter == pytest.approx(40.0)
    np.testing.assert_allclose(p.centroid, [5.0, 5.0])
    centre, radius = p.inscribed_circle()
    np.testing.assert_allclose(centre, [5.0, 5.0], atol=1e-9)
    assert radius == pytest.approx(5.0)
    assert p.shrunk(1.5).area == pytest.approx(7.0**2)


def test_clockwise_input_is_oriented_counter_clockwise():
    p = ConvexPolygon.from_vertices(SQUARE[::-1])
    assert p.area == pytest.approx(100.0)
    assert np.all(p.signed_distances(np.array([[5.0, 5.0]])) > 0)


def test_triangle_inradius_is_twice_area_over_perimeter():
    p = ConvexPolygon.from_vertices([[0, 0], [7, 0], [2, 5]])
    assert p.inscribed_circle()[1] == pytest.approx(2 * p.area / p.perimeter, rel=1e-9)


def test_collinear_vertices_are_allowed():
    p = ConvexPolygon.from_vertices([[0, 0], [5, 0], [10, 0], [10, 10], [0, 10]])
    assert p.area == pytest.approx(100.0)


@pytest.mark.parametrize(
    "vertices, match",
    [
        ([[0, 0], [1, 0]], "at least 3"),
        ([[0, 0], [1, 0], [float("nan"), 1]], "finite"),
        ([[0, 0], [1, 0], [1, 0], [0, 1]], "coincide"),
        ([[0, 0], [1, 1], [1, 0], [0, 1]], "intersect"),  # bow tie
        ([[0, 0], [4, 0], [1, 1], [4, 4], [0, 4]], "not convex"),
        ([[0, 0], [1, 1], [2, 2]], "collinear"),
        ("not a polygon", "pairs"),
        ([[0, 0, 0], [1, 0, 0], [0, 1, 0]], "pairs"),
    ],
)
def test_bad_polygons_raise(vertices, match):
    with pytest.raises(GeometryError, match=match):
        ConvexPolygon.from_vertices(vertices)


def test_pentagram_is_self_intersecting():
    k = np.arange(5)
    star = np.stack([np.cos(4 * np.pi * k / 5), np.sin(4 * np.pi * k / 5)], axis=1)
    with pytest.raises(GeometryError, match="intersect"):
        ConvexPolygon.from_vertices(star)


def test_cell_free_region_is_at_half_thickness_from_the_walls():
    cell = Cell.from_vertices([[0, 0], [30, 0], [36, 20], [5, 28]], wall_thickness=2.0)
    free = cell.free_region
    # every free-region vertex is at distance >= t/2 from every centre-line edge
    d = cell.centerline.signed_distances(free.vertices)
    assert np.all(d >= 1.0 - 1e-9)
    assert np.min(d) == pytest.approx(1.0)
    r_free = free.inscribed_circle()[1]
    assert r_free == pytest.approx(cell.centerline.inscribed_circle()[1] - 1.0)
    assert cell.largest_disk_diameter == pytest.approx(2 * r_free)


def test_a_wall_too_thick_for_the_cell_raises():
    with pytest.raises(GeometryError, match="too thick"):
        Cell.from_vertices(SQUARE, wall_thickness=10.0)


@st.composite
def convex_polygons(draw):
    n = draw(st.integers(3, 12))
    angles = np.sort(draw(st.lists(st.floats(0, 2 * math.pi), min_size=n, max_size=n,
                                   unique=True)))
    radii = np.array(draw(st.lists(st.floats(5.0, 10.0), min_size=n, max_size=n)))
    points = np.stack([radii * np.cos(angles), radii * np.sin(angles)], axis=1)
    try:
        hull = ConvexHull(points)
    except QhullError:  # degenerate draw (nearly coincident angles)
        assume(False)
    return points[hull.vertices]


@settings(max_examples=60, deadline=None)
@given(convex_polygons(), st.floats(0.0, 0.2))
def test_small_inward_offset_follows_the_steiner_formula(points, fraction):
    """A(d) = A - P d + d^2 sum cot(theta_i / 2) while no edge vanishes."""
    try:
        p = ConvexPolygon.from_vertices(points)
    except GeometryError:
        return  # nearly degenerate hull (e.g. coincident points): rejected, as it should be
    e = p.edges
    nxt = np.roll(e, -1, axis=0)
    turn = np.arctan2(e[:, 0] * nxt[:, 1] - e[:, 1] * nxt[:, 0], np.einsum("ij,ij->i", e, nxt))
    interior = math.pi - turn
    cot_sum = np.sum(1.0 / np.tan(interior / 2.0))
    r = p.inscribed_circle()[1]
    # the offset keeps all edges while d * cot(theta/2) stays below each edge's share
    lengths = np.linalg.norm(e, axis=1)
    cot = 1.0 / np.tan(interior / 2.0)
    d_max = np.min(lengths / (np.roll(cot, 1) + cot))  # edge i: corners at vertices i, i+1
    d = fraction * min(r, d_max)
    if d <= 0:
        return
    expected = p.area - p.perimeter * d + d**2 * cot_sum
    assert p.shrunk(d).area == pytest.approx(expected, rel=1e-9, abs=1e-9)
