"""The ring DEM restricted to one cell (multiscale.ring.cell): held as the cell FEM is
(corner hubs clamped, the rest of the ring fixed), balanced, symmetric, and the outer
wall's deflection against the beam's closed forms."""

import numpy as np
import pytest

from multiscale.dem.packing import read_packings, shipped_packings
from multiscale.errors import ParameterError
from multiscale.fem.cell import symmetric_disk
from multiscale.ring import _kernels as kern
from multiscale.ring.cell import one_cell, pressure_ramp


def _packing(name):
    packing = read_packings(shipped_packings()[name])[0]
    return packing.positions_mm, 2.0 * packing.radii_mm


@pytest.fixture(scope="module")
def empty():
    return one_cell(np.zeros((0, 2)), np.zeros(0))


@pytest.fixture(scope="module")
def empty_necks():
    return one_cell(np.zeros((0, 2)), np.zeros(0), hinge_at_neck=True)


def test_only_cell_zero_moves_and_its_corner_hubs_are_held(empty):
    ring = empty.ring
    free = np.setdiff1d(np.arange(empty.model.n_nodes), empty.fixed_nodes)
    walls = {int(n) for w in ring.cell_bonds[0] for n in empty.model.structure.wall_nodes[w]}
    assert set(free.tolist()) == walls - set(empty.corner_nodes)
    assert len(empty.corner_nodes) == 4
    # the outer wall's middle hubs are free: the cell's loop without its corners
    assert set(ring.cell_nodes[0]) - set(empty.corner_nodes) <= set(free.tolist())


def _assert_one_neck_turns(cell, pivot, node, psi=0.01):
    """Turning ``node`` about ``pivot`` by psi costs the hinges 1/2 k_theta psi^2."""
    model = cell.model
    x = model.initial_state()
    c, s = np.cos(psi), np.sin(psi)
    d = x[node] - x[pivot]
    x[node] = x[pivot] + np.array([c * d[0] - s * d[1], s * d[0] + c * d[1]])
    parts = model.energy_and_forces(x, cell.load(0.0))[1]
    k = model.stiffness.k_theta_nmm_per_rad
    assert parts[kern.HINGE] == pytest.approx(0.5 * k * psi**2, rel=1e-9)


def test_a_wall_end_turns_against_a_clamped_hub_through_one_neck(empty):
    """Turning the first segment of the inner wall about its corner hub by psi costs the
    hinges 1/2 k_theta psi^2 exactly (one neck to a hub that does not turn), where the
    ring's freely turning hub of three walls gave (1/3 k_theta) psi^2 (two springs of
    k_theta/3 to the other walls' ends, the hub at their mean)."""
    model = empty.model
    ring = empty.ring
    w = ring.inner_bond(0)
    chain = model.structure.wall_nodes[w]
    hub, first = int(chain[0]), int(chain[1])
    assert hub in empty.corner_nodes
    _assert_one_neck_turns(empty, hub, first)


def test_with_printed_necks_a_wall_turns_at_its_neck_against_the_clamped_hub(empty_necks):
    """Necks at their printed place: cell 0's stubs at a clamped corner are free nodes
    held by the rigid hub to the fixed neighbours' stubs, and turning the inner wall
    beyond its neck by psi costs that neck 1/2 k_theta psi^2 exactly."""
    cell = empty_necks
    model, ring = cell.model, cell.ring
    chain = model.structure.wall_nodes[ring.inner_bond(0)]
    hub, stub, beyond = (int(n) for n in chain[:3])
    assert hub in cell.corner_nodes and hub in cell.fixed_nodes
    assert stub not in cell.fixed_nodes
    _assert_one_neck_turns(cell, stub, beyond)


@pytest.mark.parametrize("which", ["empty", "empty_necks"])
def test_the_empty_cell_bows_in_between_the_beams_bounds_and_balances(which, request):
    """The outer wall (three segments on necks, clamped corner hubs through necks) under
    P bows inward by less than a pinned beam of its chord and more than a clamped one:
    mean deflections q L^4 / (120 E I) and q L^4 / (720 E I), q = P h. Its reactions on
    the held nodes balance the pressure's resultant on the free ones. With the necks at
    their printed place the clamped bound is the beam between the corner necks (the chord
    less the two rigid stubs): the stubs carry the clamp 4.3 mm into the span."""
    empty = request.getfixturevalue(which)
    p = 0.0035
    resp = pressure_ramp(empty, [p])
    model, ring = empty.model, empty.ring
    st = model.stiffness
    ei = st.bending_rigidity_nmm2(ring.wall_thickness, ring.height)
    chord = np.linalg.norm(ring.nodes[empty.outer_chain[-1]] - ring.nodes[empty.outer_chain[0]])
    q = p * ring.height
    span = chord - 2.0 * model.structure.neck_offset_mm
    clamped, pinned = q * span**4 / (720 * ei), q * chord**4 / (120 * ei)
    w = resp.inward_displacement_mm[0]
    assert clamped < w < pinned, (clamped, w, pinned)
    x = resp.states[0]
    internal = model.energy_and_forces(x)[2]
    total = model.energy_and_forces(x, empty.load(p))[2]
    pressure = total - internal
    free = np.setdiff1d(np.arange(model.n_nodes), empty.fixed_nodes)
    assert np.abs(total[free]).max() < 1e-6  # FIRE's tolerance
    # the supports' reaction (minus the walls' forces on the held nodes) and the
    # pressure's resultant cancel, to the free nodes' residual forces
    reaction = -internal[empty.fixed_nodes].sum(axis=0)
    np.testing.assert_allclose(reaction + pressure[free].sum(axis=0), 0.0,
                               atol=len(free) * 1e-6)
    assert resp.area_change_mm2[0] < 0


def test_a_centred_disk_gives_a_mirror_symmetric_cell():
    centre, diameter = symmetric_disk(clearance_mm=0.0)
    cell = one_cell([centre], [diameter])  # touching its walls at rest
    resp = pressure_ramp(cell, [0.005])
    x = resp.states[0]
    model = cell.model
    angle = np.pi / cell.ring.n_cells
    axis = np.array([np.cos(angle), np.sin(angle)])
    mirror = 2 * np.outer(axis, axis) - np.eye(2)
    nodes = np.setdiff1d(np.arange(model.n_nodes), cell.fixed_nodes)
    rest = model.structure.rest_nodes_mm
    # the mirror image of every free node's rest place is a free node's rest place
    image = rest[nodes] @ mirror.T
    match = np.argmin(np.linalg.norm(rest[nodes][None] - image[:, None], axis=2), axis=1)
    np.testing.assert_allclose(rest[nodes][match], image, atol=1e-9)
    # and it moves as the mirror image of that node's motion
    np.testing.assert_allclose(x[nodes][match], x[nodes] @ mirror.T, atol=1e-5)
    disk = x[model.n_nodes]
    assert abs(disk @ np.array([-axis[1], axis[0]])) < 1e-5
    forces = resp.contact_forces_n
    walls = {k: v[0] for k, v in forces.items() if "wall" in k}
    # the radial walls (edges 0 and 4 of the loop) push alike
    assert walls.get("disk 0-wall 0", 0.0) == pytest.approx(walls.get("disk 0-wall 4", 0.0),
                                                            rel=1e-4, abs=1e-6)


def test_bad_disks_are_refused():
    with pytest.raises(ParameterError, match="one diameter per centre"):
        one_cell([[0.0, 70.0]], [10.0, 12.0])
    with pytest.raises(ParameterError, match="> 0"):
        one_cell([[0.0, 70.0]], [-1.0])
    with pytest.raises(ParameterError, match="pressure_mpa"):
        one_cell(np.zeros((0, 2)), np.zeros(0)).load(float("nan"))
