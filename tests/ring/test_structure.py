"""The ring's walls as segmented beams: counts, loops, the as-built rest state."""

import math

import numpy as np
import pytest

from multiscale.errors import GeometryError, ParameterError
from multiscale.geometry import Ring
from multiscale.geometry.polygon import polygon_area
from multiscale.ring.structure import Imperfection, WallStructure


@pytest.fixture(scope="module")
def ring():
    return Ring()


def test_one_segment_per_wall_is_the_ring_itself(ring):
    s = WallStructure.build(ring)
    assert s.n_nodes == ring.n_nodes and s.n_segments == ring.n_bonds
    np.testing.assert_array_equal(s.bonds, ring.bonds)
    np.testing.assert_allclose(s.rest_lengths_mm, ring.bond_lengths, rtol=1e-15)
    assert s.n_hinges == len(ring.joints) == len(s.joints)


def test_segments_split_every_wall_into_equal_parts_no_longer_than_asked(ring):
    s = WallStructure.build(ring, segment_length_mm=5.0)
    assert s.rest_lengths_mm.max() <= 5.0 + 1e-12
    for w, chain in enumerate(s.wall_nodes):
        n = len(chain) - 1
        assert n == math.ceil(ring.bond_lengths[w] / 5.0)
        lengths = s.rest_lengths_mm[s.segments_of_wall(w)]
        np.testing.assert_allclose(lengths, ring.bond_lengths[w] / n, rtol=1e-12)
    # every interior node joins two segments; straight walls: bending rest angle pi
    assert len(s.joints) == s.n_hinges + (s.n_nodes - ring.n_nodes)
    np.testing.assert_allclose(np.abs(s.rest_angles[s.n_hinges:]), np.pi, atol=1e-9)


def test_hinge_angles_are_the_cell_corners(ring):
    coarse, fine = WallStructure.build(ring), WallStructure.build(ring, 4.0)
    np.testing.assert_allclose(fine.rest_angles[: fine.n_hinges],
                               coarse.rest_angles[: coarse.n_hinges], atol=1e-12)


def test_loops_enclose_the_ring_areas(ring):
    s = WallStructure.build(ring, 5.0)
    x = s.rest_nodes_mm
    assert polygon_area(x[s.cavity_loop]) == pytest.approx(ring.cavity_area, rel=1e-12)
    assert polygon_area(x[s.outer_loop]) == pytest.approx(ring.outer_area, rel=1e-12)
    total = sum(polygon_area(x[loop]) for loop in s.cell_loops)
    assert total == pytest.approx(ring.outer_area - ring.cavity_area, rel=1e-12)
    for k, segs in enumerate(s.cell_segments):
        assert set(s.segment_wall[segs]) == set(ring.cell_bonds[k])


def test_imperfection_moves_the_rest_state_reproducibly(ring):
    a = WallStructure.build(ring, 5.0, Imperfection(0.3, seed=7))
    b = WallStructure.build(ring, 5.0, Imperfection(0.3, seed=7))
    c = WallStructure.build(ring, 5.0, Imperfection(0.3, seed=8))
    np.testing.assert_array_equal(a.rest_nodes_mm, b.rest_nodes_mm)
    assert not np.allclose(a.rest_nodes_mm, c.rest_nodes_mm)
    moved = a.rest_nodes_mm[: ring.n_nodes] - ring.nodes
    rms = np.sqrt(np.mean(np.sum(moved**2, axis=1)))
    assert 0.2 < rms < 0.4  # RMS displacement = amplitude, 64 samples
    # rest lengths and angles follow the moved nodes: walls straight between them
    assert not np.allclose(a.rest_lengths_mm, WallStructure.build(ring, 5.0).rest_lengths_mm)
    np.testing.assert_allclose(np.abs(a.rest_angles[a.n_hinges:]), np.pi, atol=1e-9)


def test_walls_that_touch_at_rest_and_bad_values_are_refused(ring):
    with pytest.raises(GeometryError, match="imperfection amplitude"):
        WallStructure.build(ring, 5.0, Imperfection(20.0, seed=1))
    with pytest.raises(ParameterError, match="segment_length_mm"):
        WallStructure.build(ring, -1.0)
    with pytest.raises(ParameterError, match="amplitude_mm"):
        Imperfection(-0.1)


def test_the_printed_hinges_are_necks_on_a_free_hub():
    """At a node of m walls each wall ends in a neck k_theta on a hub that turns freely:
    turning the walls by psi_i stores 1/2 k_theta sum (psi_i - mean psi)^2 (the hub at
    the mean); a corner of two walls is two necks in series, k_theta / 2."""
    from multiscale.ring import RingModel, Stiffness
    from multiscale.ring import _kernels as kern
    from multiscale.ring.structure import AsBuilt

    k = 173.5
    # 5 mm segments: every wall has its own first interior node at each end
    model = RingModel.build(Ring(), "empty", Stiffness.default(k_theta_nmm_per_rad=k),
                            as_built=AsBuilt(segment_length_mm=5.0, imperfection_mm=0.0))
    walls = model.structure
    x0 = model.initial_state()
    rng = np.random.default_rng(3)
    for node in (0, 16, 17):  # inner (3 walls), outer corner (3 walls), outer joint (2)
        ends = sorted({int(j) for row in walls.joints[: walls.n_hinges] if row[0] == node
                       for j in row[1:]})
        assert len(ends) == (2 if node == 17 else 3)
        psi = rng.normal(scale=1e-3, size=len(ends))
        x = x0.copy()
        for e, turn in zip(ends, psi, strict=True):
            c, s = np.cos(turn), np.sin(turn)
            d = x0[e] - x0[node]
            x[e] = x0[node] + [c * d[0] - s * d[1], s * d[0] + c * d[1]]
        hinge = model.energy_and_forces(x)[1][kern.HINGE]
        expected = 0.5 * k * np.sum((psi - psi.mean()) ** 2)
        assert hinge == pytest.approx(expected, rel=1e-5)


@pytest.mark.parametrize("necks", [False, True])
def test_every_segment_lies_on_its_wall_in_order(ring, necks):
    """Each wall's chain of nodes is its segments, end to end, and each segment is
    labelled with its wall: the disks' contacts find a wall through these labels."""
    walls = WallStructure.build(ring, 10.0, None, hubs=True, necks=necks)
    assert len(walls.segment_wall) == walls.n_segments
    for w, chain in enumerate(walls.wall_nodes):
        segments = walls.segments_of_wall(w)
        np.testing.assert_array_equal(walls.bonds[segments], np.stack([chain[:-1], chain[1:]], 1))
        a, b = walls.rest_nodes_mm[chain[0]], walls.rest_nodes_mm[chain[-1]]
        # every node on the straight wall between its ends, in order
        t = (walls.rest_nodes_mm[chain] - a) @ (b - a) / np.sum((b - a) ** 2)
        assert np.all(np.diff(t) > 0)
        np.testing.assert_allclose(a + t[:, None] * (b - a), walls.rest_nodes_mm[chain],
                                   atol=1e-9)


def test_printed_necks_turn_at_their_place_on_a_rigid_hub():
    """With the necks at their printed place each wall's second and second-to-last nodes
    lie at the neck's centre (Hinge.neck_centre from the node); turning the wall beyond a
    neck about it by psi costs that one neck 1/2 k_theta psi^2 exactly, and every pair of
    stubs at a hub is held by a spring of E A d (the hub rigid, ~1700 k_theta)."""
    from multiscale.ring import RingModel, Stiffness
    from multiscale.ring import _kernels as kern
    from multiscale.ring.structure import AsBuilt

    ring = Ring()
    k = 173.5
    st = Stiffness.default(k_theta_nmm_per_rad=k)
    model = RingModel.build(ring, "empty", st, as_built=AsBuilt(
        segment_length_mm=10.0, imperfection_mm=0.0, hinge_at_neck=True))
    walls = model.structure
    d = ring.hinge.neck_centre(ring.wall_thickness)
    assert walls.neck_offset_mm == d
    x0 = model.initial_state()
    for chain in walls.wall_nodes:
        for end, neck in ((chain[0], chain[1]), (chain[-1], chain[-2])):
            assert np.linalg.norm(x0[neck] - x0[end]) == pytest.approx(d, rel=1e-12)
    chain = walls.wall_nodes[ring.inner_bond(0)]
    neck, beyond = int(chain[1]), int(chain[2])
    psi = 0.01
    c, s = np.cos(psi), np.sin(psi)
    x = x0.copy()
    r = x0[beyond] - x0[neck]
    x[beyond] = x0[neck] + [c * r[0] - s * r[1], s * r[0] + c * r[1]]
    assert model.energy_and_forces(x)[1][kern.HINGE] == pytest.approx(0.5 * k * psi**2,
                                                                     rel=1e-9)
    h, n_hub = walls.n_hinges, walls.n_hub_joints
    hubs = walls.joints[h:h + n_hub]
    stubs = {int(n) for chain in walls.wall_nodes for n in (chain[1], chain[-2])}
    assert set(hubs[:, 0]) == set(range(ring.n_nodes))
    assert set(hubs[:, 1:].ravel()) == stubs
    # 3 walls at every corner: 3 pairs; 2 at the outer wall's middle hubs: 1 pair
    assert n_hub == 3 * 2 * ring.n_cells + (ring.n_nodes - 2 * ring.n_cells)
    ei = st.bending_rigidity_nmm2(ring.wall_thickness, ring.height)
    k_hub = model._arrays["k_joint"][h:h + n_hub]
    np.testing.assert_allclose(k_hub, 12 * ei * d / ring.wall_thickness**2, rtol=1e-12)
    assert k_hub.min() > 1000 * k
