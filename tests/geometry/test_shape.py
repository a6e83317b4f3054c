"""The cell's shape parameters: closed forms, the default kept bit for bit, sizing."""

import math
from pathlib import Path

import numpy as np
import pytest

from multiscale import GeometryError, Ring
from multiscale.config import ring_from_config
from multiscale.geometry import polygon_area
from multiscale.geometry.shape import SIZE_RTOL, CellShape, outer_nodes, sized

WEDGE = 2.0 * math.pi / 16


def test_default_joints_leave_the_ring_bit_identical():
    default = Ring()
    same = Ring(joint_spacing=None, joint_offset=0.0)
    assert np.array_equal(default.nodes, same.nodes)
    # records (calibration keys, study caches) of a default ring are unchanged
    assert "joint_spacing" not in default.parameters()
    assert "joint_offset" not in default.parameters()


def test_equal_spacing_on_the_circle_is_the_default_cell():
    explicit = CellShape(joint_spacing=1.0 / 3.0, joint_offset=0.0).cell
    assert np.allclose(explicit.centerline.vertices, Ring().cell.centerline.vertices,
                       atol=1e-12)


@pytest.mark.parametrize(("spacing", "offset"), [(0.3, 0.0), (0.45, 6.0), (0.28, -1.0)])
def test_joints_sit_where_the_parameters_say(spacing, offset):
    ring = Ring(joint_spacing=spacing, joint_offset=offset)
    outer = ring.nodes[16:].reshape(16, 3, 2)
    radii = np.hypot(outer[..., 0], outer[..., 1])
    assert np.allclose(radii[:, 0], ring.outer_radius)
    assert np.allclose(radii[:, 1:], ring.outer_radius + offset)
    # the middle ("straight") element is the chord over s times the cell's angle
    middle = ring.bond_lengths[ring.middle_outer_bond(0)]
    assert middle == pytest.approx(2.0 * (ring.outer_radius + offset) * math.sin(spacing *
                                                                                  WEDGE / 2))
    # mirror symmetry of the cell about its bisector: the two side elements are equal
    assert ring.bond_lengths[ring.outer_bond(0)] == pytest.approx(
        ring.bond_lengths[ring.outer_bond(2)], rel=1e-12)


@pytest.mark.parametrize(("spacing", "offset"), [(0.3, 2.0), (0.5, 10.0)])
def test_topology_is_kept(spacing, offset):
    ring = Ring(joint_spacing=spacing, joint_offset=offset)
    assert (ring.n_nodes, ring.n_bonds) == (64, 80)
    assert ring.nontrivial_zero_modes == 45  # from the rigidity matrix's rank
    assert ring.states_of_self_stress == 0


def test_cell_area_is_the_sum_of_its_triangles():
    shape = CellShape(100.0, 140.0, 0.4, 5.0)
    r = [140.0, 145.0, 145.0, 140.0]
    a = [0.0, 0.3 * WEDGE, 0.7 * WEDGE, WEDGE]
    fan = sum(0.5 * r[i] * r[i + 1] * math.sin(a[i + 1] - a[i]) for i in range(3))
    expected = fan - 0.5 * 100.0**2 * math.sin(WEDGE)
    assert polygon_area(shape.vertices()) == pytest.approx(expected, rel=1e-12)
    assert shape.cell.centerline.area == pytest.approx(expected, rel=1e-12)


def _touches_inner_chord(cell) -> bool:
    free = cell.free_region
    centre, radius = free.inscribed_circle()
    gaps = centre @ free.inward_normals.T - free.offsets - radius
    return bool(gaps[-1] < 1e-6 * radius)  # the inner chord is the last edge


@pytest.mark.parametrize(("known", "branch"), [
    ((102.46, 147.81, 1.0 / 3.0, 0.0), "wide"),   # the default ring
    ((96.0, 141.0, 0.3, 0.0), "deep"),
    ((108.0, 148.0, 0.4, 4.0), "wide"),
    ((93.0, 133.0, 0.5, 12.0), "deep"),
])
def test_sizing_round_trip(known, branch):
    """The radii of a known cell come back from its free area and largest disk; the
    other branch is another cell with the same two measures."""
    cell = CellShape(*known).cell
    assert _touches_inner_chord(cell) == (branch == "wide")
    found = sized(known[2], known[3], cell.free_area, cell.largest_disk_diameter,
                  branch=branch)
    assert (found.inner_radius, found.outer_radius) == pytest.approx(known[:2], abs=1e-6)
    other = sized(known[2], known[3], cell.free_area, cell.largest_disk_diameter,
                  branch="deep" if branch == "wide" else "wide")
    assert abs(other.outer_radius - known[1]) > 0.1
    assert other.cell.free_area == pytest.approx(cell.free_area, rel=2 * SIZE_RTOL)
    assert other.cell.largest_disk_diameter == pytest.approx(cell.largest_disk_diameter,
                                                             rel=2 * SIZE_RTOL)
    assert _touches_inner_chord(other.cell) == (branch != "wide")


def test_outer_nodes_closed_form():
    nodes = outer_nodes(16, 150.0, 1.0 / 3.0, 0.0)
    j = np.arange(48)
    expected = 150.0 * np.stack([np.cos(2 * np.pi * j / 48), np.sin(2 * np.pi * j / 48)], 1)
    assert np.allclose(nodes, expected, atol=1e-12)


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"joint_spacing": 1.2}, "joint_spacing must lie in"),
    ({"joint_spacing": 0.0}, "joint_spacing must lie in"),
    ({"joint_offset": float("nan")}, "joint_offset must be finite"),
    ({"joint_offset": -50.0}, "inside the inner radius"),
    ({"outer_segments": 2, "joint_offset": 1.0}, "with outer_segments = 2"),
    ({"joint_spacing": 0.7, "joint_offset": -3.0}, "not convex"),
])
def test_bad_joints_raise_with_the_value(kwargs, match):
    with pytest.raises(GeometryError, match=match):
        Ring(**kwargs)


def test_unsizeable_targets_say_so():
    with pytest.raises(GeometryError, match="holds at most"):
        sized(0.3, 0.0, 2084.0, 80.0)  # an 80 mm disk cannot fit a 2084 mm2 cell
    with pytest.raises(GeometryError, match="branch must be one of"):
        sized(0.3, 0.0, 2084.0, 45.0, branch="tall")


def test_a_config_file_sets_the_joints(tmp_path):
    cfg = tmp_path / "cell.toml"
    cfg.write_text("inner_radius = 95.0\nouter_radius = 140.0\njoint_spacing = 0.4\n"
                   "joint_offset = 5.0\n")
    ring = ring_from_config(cfg)
    assert ring.parameters()["joint_spacing"] == 0.4
    assert np.array_equal(ring.nodes, CellShape(95.0, 140.0, 0.4, 5.0).ring().nodes)


PRESET = Path(__file__).resolve().parents[2] / "studies" / "presets" / "paper_cell.toml"


def test_the_paper_cell_preset_meets_the_single_disk_phi_and_keeps_the_topology():
    ring = ring_from_config(PRESET)
    for d, phi in zip((44.0, 44.5, 45.0), (0.730, 0.746, 0.763), strict=True):
        assert abs(ring.packing_fraction(d) - phi) < 0.001
    assert (ring.n_nodes, ring.n_bonds, ring.nontrivial_zero_modes) == (64, 80, 45)
    ring.check_hinges_fit()  # every wall holds its two printed hinges
