"""The ring of DESIGN.md section 2: counts, rigidity, cells, validation."""

import dataclasses
import math

import numpy as np
import pytest

from multiscale import GeometryError, Ring
from multiscale.geometry import polygon_area


@pytest.fixture(scope="module")
def ring():
    return Ring()


def test_default_counts(ring):
    assert ring.n_nodes == len(ring.nodes) == 64
    assert ring.n_bonds == len(ring.bonds) == 80
    assert ring.zero_modes == 48
    assert ring.nontrivial_zero_modes == 45
    assert ring.states_of_self_stress == 0


def test_default_cell_measures(ring):
    assert ring.cell_free_area == pytest.approx(2084.0, abs=5.0)
    assert ring.largest_disk_diameter == pytest.approx(45.0, abs=0.1)
    phis = [round(ring.packing_fraction(d), 3) for d in (44.0, 44.5, 45.0)]
    assert phis == [0.730, 0.746, 0.763]


def test_zero_modes_come_from_the_rank_not_the_formula(ring):
    # rigid-body motions are in the null space of the rigidity matrix
    x = ring.nodes
    translations = [np.tile([1.0, 0.0], ring.n_nodes), np.tile([0.0, 1.0], ring.n_nodes)]
    rotation = np.stack([-x[:, 1], x[:, 0]], axis=1).ravel()
    for u in [*translations, rotation]:
        assert np.allclose(ring.rigidity_matrix @ u, 0.0, atol=1e-9)
    s = np.linalg.svd(ring.rigidity_matrix, compute_uv=False)
    # a clear gap: the smallest kept singular value is far from round-off
    assert s.min() > 1e-3


@pytest.mark.parametrize("n_cells", [3, 5, 8, 16, 24, 40])
@pytest.mark.parametrize("outer_segments", [2, 3, 4, 5])
def test_maxwell_rule_holds_without_self_stress(n_cells, outer_segments):
    r = Ring(n_cells=n_cells, outer_segments=outer_segments, inner_radius=100.0,
             outer_radius=160.0, hinge_length=0.5)
    assert r.n_nodes == n_cells * (1 + outer_segments)
    assert r.n_bonds == n_cells * (2 + outer_segments)
    assert r.zero_modes == 2 * r.n_nodes - r.n_bonds == n_cells * outer_segments
    assert r.states_of_self_stress == 0


@pytest.mark.parametrize("n_cells", [3, 6, 16])
def test_one_outer_segment_has_one_state_of_self_stress(n_cells):
    """Radial spokes are perpendicular to a counter-rotation of the two polygons."""
    r = Ring(n_cells=n_cells, outer_segments=1, inner_radius=100.0, outer_radius=160.0,
             hinge_length=0.5)
    assert r.zero_modes == 2 * r.n_nodes - r.n_bonds + 1
    assert r.states_of_self_stress == 1
    # the counter-rotation: inner nodes turn one way, outer the other
    x = r.nodes
    u = np.stack([-x[:, 1], x[:, 0]], axis=1)
    u[r.n_cells:] *= -1.0
    assert np.allclose(r.rigidity_matrix @ u.ravel(), 0.0, atol=1e-9)


def test_cells_partition_the_annulus(ring):
    total = sum(c.centerline.area for c in ring.cells)
    assert total == pytest.approx(ring.outer_area - ring.cavity_area, rel=1e-12)
    areas = [c.centerline.area for c in ring.cells]
    assert np.ptp(areas) < 1e-9 * areas[0]
    for loop, cell in zip(ring.cell_nodes, ring.cells, strict=True):
        assert polygon_area(ring.nodes[list(loop)]) > 0  # counter-clockwise
        assert np.array_equal(cell.centerline.vertices, ring.nodes[list(loop)])


def test_cell_bonds_join_consecutive_loop_nodes(ring):
    for loop, bonds in zip(ring.cell_nodes, ring.cell_bonds, strict=True):
        for i, b in enumerate(bonds):
            assert set(ring.bonds[b]) == {loop[i], loop[(i + 1) % len(loop)]}
    # each radial wall is shared by two cells, each other wall belongs to one
    counts = np.bincount(np.concatenate(ring.cell_bonds), minlength=ring.n_bonds)
    assert np.all(counts[ring.bond_kinds == 2] == 2)
    assert np.all(counts[ring.bond_kinds != 2] == 1)


def test_joints_are_the_cell_corners(ring):
    assert len(ring.joints) == ring.n_cells * (ring.outer_segments + 3)
    for k in range(ring.n_cells):
        rows = ring.joints[ring.joints[:, 0] == k]
        x = ring.nodes
        angles = []
        for _, node, prev, nxt in rows:
            a, b = x[prev] - x[node], x[nxt] - x[node]
            angles.append(math.atan2(abs(a[0] * b[1] - a[1] * b[0]), a @ b))
        assert sum(angles) == pytest.approx((len(rows) - 2) * math.pi, rel=1e-12)


def test_middle_outer_bond_is_the_middle_chord(ring):
    b = ring.middle_outer_bond(0)
    mid = ring.nodes[ring.bonds[b]].mean(axis=0)
    angle = math.atan2(mid[1], mid[0])
    assert angle == pytest.approx(math.pi / ring.n_cells, abs=1e-12)


def test_ring_is_immutable(ring):
    with pytest.raises(dataclasses.FrozenInstanceError):
        ring.n_cells = 8
    with pytest.raises(ValueError):
        ring.nodes[0, 0] = 1.0


def test_from_mapping_rejects_unknown_names():
    with pytest.raises(GeometryError, match="inner_raduis"):
        Ring.from_mapping({"inner_raduis": 100.0})
    assert Ring.from_mapping({"n_cells": 12}).n_cells == 12


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"n_cells": 2}, "n_cells"),
        ({"n_cells": 4.5}, "n_cells"),
        ({"outer_segments": 0}, "outer_segments"),
        ({"inner_radius": -1.0}, "inner_radius"),
        ({"outer_radius": float("nan")}, "outer_radius"),
        ({"wall_thickness": float("inf")}, "wall_thickness"),
        ({"height": 0.0}, "height"),
        ({"inner_radius": 150.0, "outer_radius": 140.0}, "smaller than outer_radius"),
        ({"wall_thickness": 60.0, "hinge_length": 1.0}, "too thick"),
        ({"hinge_thickness": 2.5}, "thicker than the wall"),
        ({"hinge_length": 12.0}, "hinge_length"),
        ({"inner_radius": "a lot"}, "real number"),
    ],
)
def test_bad_parameters_raise_with_the_value(kwargs, match):
    with pytest.raises(GeometryError, match=match) as info:
        Ring(**kwargs)
    value = next(iter(kwargs.values()))
    shown = repr(value) if isinstance(value, str) else f"{value:g}"
    assert shown in str(info.value)


def test_cells_smaller_than_their_walls_are_refused():
    """Issue 10: wall_thickness = 40 printed "phi of one 44 mm disk 25.417"."""
    with pytest.raises(GeometryError, match="smaller than their walls") as info:
        Ring(wall_thickness=40.0)
    text = str(info.value)
    limit = float(text.rsplit("< ", 1)[1].split(" mm")[0])
    Ring(wall_thickness=0.99 * limit, hinge_thickness=0.6, hinge_length=1.0)
    cell = Ring(wall_thickness=0.99 * limit, hinge_length=1.0).cell
    assert cell.free_area > cell.centerline.area - cell.free_area
    with pytest.raises(GeometryError):
        Ring(wall_thickness=1.01 * limit, hinge_length=1.0)


def test_disks_that_cannot_fit_are_refused(ring):
    largest = ring.largest_disk_diameter
    assert ring.packing_fraction(largest) < 1.0
    with pytest.raises(GeometryError, match="does not fit a cell"):
        ring.packing_fraction(largest + 0.01)
    with pytest.raises(GeometryError, match="phi > 1"):
        ring.packing_fraction([30.0, 30.0, 30.0])
    small = Ring(n_cells=40, hinge_length=0.1)
    summary = small.summary()
    assert summary["single_disk_packing_fractions"] == {"44": None, "44.5": None, "45": None}


def test_geometry_command_refuses_walls_thicker_than_their_cells(tmp_path, capsys):
    from multiscale.cli import main

    cfg = tmp_path / "ring.toml"
    cfg.write_text("wall_thickness = 40\n")
    assert main(["geometry", "--config", str(cfg)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "smaller than their walls" in err and "25.4" not in err
    cfg.write_text("n_cells = 40\nhinge_length = 0.1\n")
    assert main(["geometry", "--config", str(cfg)]) == 0
    line = next(x for x in capsys.readouterr().out.splitlines() if "44 mm disk" in x)
    assert line.endswith("does not fit")
