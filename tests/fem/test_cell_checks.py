"""Checks of the cell FEM (issue 14, "must show"): a symmetric cell gives symmetric fields
and contact forces to the solver's tolerance; the answer converges under mesh refinement;
with rigid walls the FEM and the DEM give the same force for a disk between two walls.

Tolerances come from the numerics: the solver's residual (its convergence criterion),
the round-off of the penalty's penetrations, the discretisation's own convergence, the
fit's stated accuracy.
"""

import math

import numpy as np
import pytest
import scipy.sparse.linalg as spla
from scipy.spatial import cKDTree

from multiscale.fem._mirror import mirror_matrix, reflect
from multiscale.fem.cell import (
    CELL_OPTIONS,
    CellSetup,
    build_cell,
    pressure_ramp,
    symmetric_disk,
    wedged_disks,
)
from multiscale.geometry import Ring

COARSE = {"contact_size_mm": 0.1, "size_mm": 2.0, "wall_size_mm": 1.0, "hinge_size_mm": 0.2}
#: Machine epsilon.
EPS = np.finfo(float).eps


# ------------------------------------------------------------------ the symmetric cell
def _walls(ring):
    """Each wall of cell 0's loop (edge i: vertex i to i + 1): the inward unit normal of its
    inner face and that face's offset (normal . x = offset on the face), mm."""
    loop = ring.nodes[list(ring.cell_nodes[0])]
    out = []
    for a, b in zip(loop, np.roll(loop, -1, axis=0), strict=True):
        e = (b - a) / np.linalg.norm(b - a)
        normal = np.array([-e[1], e[0]])  # inward: the loop is counter-clockwise
        out.append((normal, float(normal @ a) + ring.wall_thickness / 2.0))
    return out


def _held(normals) -> bool:
    """Whether frictionless contacts of these normals (pushing on a disk) hold it in the
    plane: zero is strictly inside their convex hull (they span the plane positively)."""
    from scipy.optimize import linprog
    normals = np.asarray(normals, float).reshape(-1, 2)
    if np.linalg.matrix_rank(normals) < 2:
        return False
    # sum c_i n_i = 0, sum c_i = 1, c_i >= margin: feasible for some margin > 0
    result = linprog(-np.r_[np.zeros(len(normals)), 1.0],
                     A_eq=np.c_[np.r_[normals.T, np.ones((1, len(normals)))],
                                np.r_[0.0, 0.0, 0.0]],
                     b_eq=[0.0, 0.0, 1.0],
                     A_ub=np.c_[-np.eye(len(normals)), np.ones(len(normals))],
                     b_ub=np.zeros(len(normals)), bounds=[(None, None)] * (len(normals) + 1))
    return bool(result.success and -result.fun > 1e-6)


def test_no_single_centred_disk_is_held_sideways():
    # On the axis the cell is 45.0 mm between the inner wall and the outer wall's middle
    # chord, and wider between its radial walls: a centred disk that touches both radial
    # walls does not fit, so any centred disk has room to slide along the walls it
    # touches (the FEM's earlier symmetry attempt drifted sideways and did not converge).
    ring = Ring()
    walls = _walls(ring)
    angle = math.pi / ring.n_cells
    centre, diameter = symmetric_disk(ring)
    assert diameter == pytest.approx(45.0, abs=0.01)
    radial = [w for w in (0, len(walls) - 2)]
    clearance = [walls[w][0] @ centre - walls[w][1] - diameter / 2.0 for w in radial]
    np.testing.assert_allclose(clearance, 0.69, atol=0.01)
    # the smallest centred disk touching both radial walls: s sin(pi/n) - t/2 = R
    radius = lambda s: s * math.sin(angle) - ring.wall_thickness / 2.0  # noqa: E731
    inner_face = walls[-1][1]  # the inner wall's normal is the axis
    s = (inner_face - ring.wall_thickness / 2.0) / (1.0 - math.sin(angle))  # touches it too
    assert 2.0 * radius(s) > diameter + 1.0
    # the 45 mm disk touches the inner wall and the middle chord only: not held
    assert not _held(_pushes(np.array([centre]), np.array([diameter / 2.0]), 0, walls, 1e-3))
    # ... and every disk of the five-disk cell of the symmetry test below is held
    centres, diameters = wedged_disks(ring)
    for k in range(len(diameters)):
        assert _held(_pushes(centres, diameters / 2.0, k, walls, 1e-9)), f"disk {k}"


def _pushes(centres, radii, k, walls, tol):
    """The unit normals of the contacts (gap below ``tol`` mm) pushing on disk k."""
    out = []
    for j in range(len(radii)):
        gap = np.linalg.norm(centres[k] - centres[j]) - radii[j] - radii[k]
        if j != k and gap < tol:
            out.append((centres[k] - centres[j]) / np.linalg.norm(centres[k] - centres[j]))
    out += [n for n, o in walls if n @ centres[k] - o - radii[k] < tol]
    return out


@pytest.fixture(scope="module")
def wedged(tmp_path_factory):
    centres, diameters = wedged_disks()
    return build_cell(CellSetup(centres, diameters, symmetric=True, **COARSE),
                      mesh_dir=tmp_path_factory.mktemp("wedged"))


WEDGED_PRESSURES = [0.005, 0.01]


@pytest.fixture(scope="module")
def wedged_ramp(wedged):
    return pressure_ramp(wedged, WEDGED_PRESSURES)


def _state(cell, displacement, pressure):
    """The residual (n_dofs,), the tangent and the contact states at a converged state."""
    model = cell.model
    u = np.zeros(model.n_dofs)
    u[model.nodal_dofs.T] = displacement
    force, tangent = model.internal(u)
    states = model.contact_states(u)
    for state in states:
        force = force + state.residual()
        tangent = tangent + state.tangent()
    return u, force - cell.pressure_forces(pressure), tangent, states


def _mirrored_contact(name, partner_disk, partner_wall):
    if "wall" in name:
        j, w = (int(s.split()[1]) for s in name.split("-"))
        return f"disk {partner_disk[j]}-wall {partner_wall[w]}"
    j, k = sorted(partner_disk[int(s.split()[1])] for s in name.split("-"))
    return f"disk {j}-disk {k}"


def test_a_symmetric_cell_has_symmetric_fields_and_contact_forces(wedged, wedged_ramp):
    """The five held disks of :func:`wedged_disks` on the mirrored mesh under a pressure.

    The exact discrete equilibrium u* is symmetric; the solver stops at u with a
    residual r below rtol x scale. For the penalty problem at a fixed active set and
    pairing (linear elasticity: the residual is affine in u) u - u* = K^-1 r exactly,
    so u's asymmetry is at most 2 |K^-1 r| plus the round-off of a solve with the
    tangent's condition number kappa; a contact force carries in addition the
    round-off of its penetrations (k eps |x| per node, k the nodal penalty spring).
    """
    cell, model = wedged, wedged.model
    point, direction = cell.setup.axis
    tangent_dir = cell.setup.tangent
    points = model.points
    distance, partner = cKDTree(points).query(reflect(points, point, direction))
    assert distance.max() < 1e-9  # the mesh is its own mirror image
    held = np.concatenate([cell.hubs[i] for i in cell.corner_hubs])
    fixed = model.node_dofs(held)
    free = np.setdiff1d(np.arange(model.n_dofs), fixed)
    mirror = mirror_matrix(direction)
    partner_disk = {0: 0, 1: 2, 2: 1, 3: 4, 4: 3}
    loop = cell.setup.loop
    middles = 0.5 * (loop + np.roll(loop, -1, axis=0))
    partner_wall = {w: int(np.argmin(np.linalg.norm(middles - m, axis=1)))
                    for w, m in enumerate(reflect(middles, point, direction))}
    disk0 = np.unique(model.mesh.t[:, cell.fem_mesh.elements("disk_0")])
    curve = wedged_ramp
    for i, pressure in enumerate(WEDGED_PRESSURES):
        displacement = curve.fields.displacement[i]
        u, residual, stiffness, states = _state(cell, displacement, pressure)
        scale = max(np.linalg.norm(cell.pressure_forces(pressure)),
                    np.linalg.norm(residual[fixed]))
        assert np.linalg.norm(residual[free]) <= CELL_OPTIONS.rtol * scale
        matrix = stiffness[free][:, free].tocsc()
        error = np.zeros(model.n_dofs)
        error[free] = spla.splu(matrix).solve(residual[free])
        exact = u - error
        _, _, _, exact_states = _state(cell, model.displacement(exact), pressure)
        for a, b in zip(states, exact_states, strict=True):  # the same piecewise-linear piece
            assert np.array_equal(a.gap <= 0.0, b.gap <= 0.0)
            assert np.array_equal(a.pairing, b.pairing)
        smallest = spla.eigsh(matrix, k=1, sigma=0, which="LM", return_eigenvectors=False)[0]
        largest = spla.eigsh(matrix, k=1, which="LA", tol=1e-3, return_eigenvectors=False)[0]
        roundoff = EPS * largest / smallest * np.abs(displacement).max()
        # in the cell's frame (along the axis a, across it t): u_t flips, u_a is the same
        frame = np.array([direction, tangent_dir])
        mine, theirs = displacement @ frame.T, displacement[partner] @ frame.T
        asymmetry = np.abs(np.c_[theirs[:, 0] - mine[:, 0], theirs[:, 1] + mine[:, 1]]).max()
        tolerance = 2.0 * np.abs(error).max() + roundoff
        print(f"P = {pressure} MPa: asymmetry {asymmetry:.2e} mm, tolerance {tolerance:.2e} mm "
              f"(2 |K^-1 r| {2 * np.abs(error).max():.2e}, round-off {roundoff:.2e}), "
              f"|u| {np.abs(displacement).max():.3g} mm")
        assert asymmetry <= tolerance
        exact_disp = model.displacement(exact)
        assert np.abs(exact_disp[partner] - exact_disp @ mirror.T).max() <= roundoff
        # the centred disk moves inward along the axis, not across it
        mean = displacement[disk0].mean(axis=0)
        assert abs(mean @ tangent_dir) <= tolerance
        assert mean @ direction < -100.0 * tolerance
        # mirrored contacts carry the same force
        forces, exact_forces = cell.contact_forces(states), cell.contact_forces(exact_states)
        k = max(float(s.stiffness.max()) for s in states)
        nodes = max(int(np.count_nonzero(s.gap <= 0.0)) for s in states)
        floor = 2.0 * nodes * k * EPS * np.abs(points).max()
        worst = 0.0
        loaded = [name for name, f in forces.items() if f > 0.1 * max(forces.values())]
        assert len(loaded) == 12  # the four disk-disk and eight disk-wall contacts
        for name in loaded:
            other = _mirrored_contact(name, partner_disk, partner_wall)
            allowed = (abs(forces[name] - exact_forces[name])
                       + abs(forces[other] - exact_forces[other]) + floor)
            worst = max(worst, abs(forces[name] - forces[other]) / allowed)
            assert abs(forces[name] - forces[other]) <= allowed, (name, other)
        print(f"   contact forces {min(forces[n] for n in loaded):.3f}-"
              f"{max(forces.values()):.3f} N: worst mirrored difference {worst:.2f} of its "
              f"tolerance (penetration round-off {floor:.1e} N)")


# ------------------------------------------------- one disk between rigid walls: FEM and DEM
def _between_walls(ring):
    """The centre of cell 0's axis between the inner wall's face and the outer wall's middle
    chord's (parallel, both normal to the axis) and their distance, mm."""
    walls = _walls(ring)
    (_, inner), (_, outer) = walls[-1], walls[len(walls) // 2 - 1]
    angle = math.pi / ring.n_cells
    axis = np.array([math.cos(angle), math.sin(angle)])
    return 0.5 * (inner - outer) * axis, -outer - inner, axis


def _dem_forces(ring, overlaps_mm, stiffness, segment_length_mm):
    """The ring DEM's force (N) on a disk pressed between the inner wall and the outer
    wall's middle chord (fixed, rigid) by ``overlaps_mm`` on each, one row per overlap:
    from the compiled kernel, the forces on the walls' nodes beyond the disk's centre
    (outer) and before it (inner), no node held; then from the model's contact list
    (what the cell comparison reads), outer and inner; and the number of (disk, wall
    segment) pairs in contact."""
    from multiscale.ring.cell import one_cell
    from multiscale.ring.loads import NO_LOAD

    centre, gap, axis = _between_walls(ring)
    rows = []
    for overlap in np.atleast_1d(overlaps_mm):
        cell = one_cell([centre], [gap + 2.0 * overlap], ring=ring, stiffness=stiffness,
                        segment_length_mm=segment_length_mm)
        model = cell.model
        x = model.initial_state()
        _, _, force = model.energy_and_forces(x, NO_LOAD)
        beyond = (x[: model.n_nodes] - centre) @ axis > 0.0
        walls = force[: model.n_nodes] @ axis
        listed = cell.contact_forces(x)
        rows.append((walls[beyond].sum(), -walls[~beyond].sum(), listed["disk 0-wall 2"],
                     listed["disk 0-wall 5"], len(model.contacts(x)["pw"])))
    return np.array(rows)


@pytest.fixture(scope="module")
def calibration_run(tmp_path_factory):
    """The FEM calibration of the ring's parts for the disk that spans cell 0 on its axis
    (45.0 mm), and its record as a file."""
    from multiscale.fem.calibrate import CalibrationConfig, calibrate

    ring = Ring()
    _, gap, _ = _between_walls(ring)
    config = CalibrationConfig.for_ring(ring, disk_diameter_mm=round(gap, 3))
    run = calibrate(config, mesh_dir=tmp_path_factory.mktemp("calibration"))
    path = tmp_path_factory.mktemp("record") / "calibration.json"
    run.calibration.to_json(path)
    return ring, run, path


@pytest.mark.parametrize("case, fitted", [("disk-plates", "disk-plates (rigid plate)"),
                                          ("disk-wall", "disk-wall")])
def test_fem_and_dem_give_the_same_force_for_a_disk_between_two_walls(calibration_run, case,
                                                                      fitted):
    """One disk between two walls at the FEM's approaches, in both models.

    ``disk-plates``: rigid walls, the FEM's disk between two rigid plates (per contact
    half the plates' approach), the DEM's disk-wall law set to the record's fit of it;
    ``disk-wall``: the ring's own disk-wall law (the record's fit of a disk on a PLA wall,
    the wall's compliance in the law) against that FEM curve. The DEM reads the record
    file as the ring does (``StiffnessChoice`` -> ``Stiffness`` -> the kernel's energy
    scale k R^alpha), its walls fixed and rigid, with 8 mm segments so that the disk
    touches each wall inside one segment (see the next test). Equal within the fit's
    stated accuracy (its largest relative error over these forces).
    """
    from multiscale.fem.calibrate import fit_springs
    from multiscale.ring.calibrated import StiffnessChoice

    ring, run, path = calibration_run
    curve = run.curves[case]
    per_contact = curve.approach_mm / (2.0 if case == "disk-plates" else 1.0)
    fit = run.calibration.fit["contacts"][fitted]
    assert fit_springs(curve.force_n, per_contact).summary() == pytest.approx(fit, rel=1e-12)
    prefactor, exponent = fit["power_prefactor"], fit["power_exponent"]
    overrides = (() if case == "disk-wall" else
                 (("k_pb_n_per_mm", prefactor), ("alpha_pb", exponent + 1.0)))
    choice = StiffnessChoice(calibration=str(path), overrides=overrides)
    dem = _dem_forces(ring, per_contact, choice, segment_length_mm=8.0)
    assert np.all(dem[:, 4] == 2)  # one segment of each wall
    # both walls, the kernel's and the contact list's forces: one force
    np.testing.assert_allclose(dem[:, :4], dem[:, :1].repeat(4, axis=1), rtol=1e-9)
    # the DEM's law, as fitted: F = A delta^n
    np.testing.assert_allclose(dem[:, 0], prefactor * per_contact ** exponent, rtol=1e-9)
    error = np.abs(dem[:, 0] / curve.force_n - 1.0)
    print(f"{case}: {len(error)} forces {curve.force_n[0]:g}-{curve.force_n[-1]:g} N, "
          f"DEM/FEM - 1 up to {error.max():.2e} (fit's stated accuracy "
          f"{fit['power_max_rel_error']:.2e}, rms {fit['power_rms_rel_error']:.2e})")
    assert error.max() <= fit["power_max_rel_error"] * (1.0 + 1e-9)


def test_a_disk_at_a_joint_of_a_walls_segments_is_pushed_once():
    """On the node between two segments of a straight wall both segments touch the disk
    with the whole overlap; merged into one contact (the q-norm of
    :func:`multiscale.ring._wall_contact.merged_wall_overlaps`) the disk feels the law
    once, over-counted by exactly 2^(2/q) for a linear spring (two equal overlaps), where
    the segments' own contacts gave twice the law."""
    from multiscale.ring._wall_contact import WALL_MERGE_Q
    from multiscale.ring.stiffness import Stiffness

    stiffness = Stiffness.default()  # linear springs: F = k_pb delta
    overlap = 1e-3
    dem = _dem_forces(Ring(), [overlap], stiffness, segment_length_mm=10.0)[0]
    assert dem[4] == 4  # two segments of each wall touch: they are still both listed
    law = stiffness.k_pb_n_per_mm * overlap
    np.testing.assert_allclose(dem[:4], law * 2.0 ** (2.0 / WALL_MERGE_Q), rtol=1e-9)
    assert 2.0 ** (2.0 / WALL_MERGE_Q) < 1.025


def _disk_beside_the_node(ring, overlap, shift_mm):
    """The one-cell DEM with the disk of :func:`_dem_forces` moved ``shift_mm`` along the
    walls (off the walls' nodes on the axis): the model, its state, the axis and the
    walls' direction."""
    from multiscale.ring.cell import one_cell
    from multiscale.ring.stiffness import Stiffness

    centre, gap, axis = _between_walls(ring)
    along = np.array([-axis[1], axis[0]])
    cell = one_cell([centre + shift_mm * along], [gap + 2.0 * overlap], ring=ring,
                    stiffness=Stiffness.default(), segment_length_mm=10.0)
    return cell.model, cell.model.initial_state(), axis, along


def _outer_push(model, x, axis):
    """The force of the disk on the outer wall's nodes along the axis, N."""
    from multiscale.ring.loads import NO_LOAD

    force = model.energy_and_forces(x, NO_LOAD)[2][: model.n_nodes] @ axis
    beyond = (x[: model.n_nodes] - x[model.n_nodes]) @ axis > 0.0
    return force[beyond].sum(), -force[~beyond].sum()


def test_off_a_walls_node_the_merged_contact_is_the_segments_own():
    """A disk 0.5 mm beside the node touches one segment of each wall (the neighbour only
    at its end, 0.5 mm away: 0.25 / 45 mm farther than the 1 um overlap reaches): the
    law, exactly. (At 1 mm the 45 mm disk meets the cell's side walls.)"""
    from multiscale.ring.stiffness import Stiffness

    overlap = 1e-3
    model, x, axis, _ = _disk_beside_the_node(Ring(), overlap, 0.5)
    law = Stiffness.default().k_pb_n_per_mm * overlap
    np.testing.assert_allclose(_outer_push(model, x, axis), law, rtol=1e-9)
    assert len(model.contacts(x)["pw"]) == 2


@pytest.mark.parametrize("shift_mm", [0.0, 0.004, 0.01, 0.03])
def test_the_merged_wall_contact_is_minus_the_gradient_of_its_energy(shift_mm):
    """Where both segments share the disk (within about sqrt(2 R delta / q) = 0.04 mm of
    the node) the forces are still minus the gradient of the energy: central
    differences of the energy along the walls and across them, against the kernel's
    force on the disk."""
    from multiscale.ring.loads import NO_LOAD

    model, x, axis, along = _disk_beside_the_node(Ring(), 2e-3, shift_mm)
    row = model.n_nodes
    force = model.energy_and_forces(x, NO_LOAD)[2][row]
    h = 1e-5
    for direction in (along, axis):
        plus, minus = x.copy(), x.copy()
        plus[row] += h * direction
        minus[row] -= h * direction
        slope = (model.energy_and_forces(plus, NO_LOAD)[0]
                 - model.energy_and_forces(minus, NO_LOAD)[0]) / (2.0 * h)
        # the difference's error is the energy's round-off over 2h: the gap (22 mm, from
        # coordinates of ~100 mm) to 1e-14 mm, times the contact's force (2 x 9 N), is
        # 2e-13 N mm, over 2e-5 mm 1e-8 N; the truncation (h^2 / 6 times the third
        # derivative) is far below
        np.testing.assert_allclose(force @ direction, -slope, rtol=0.0, atol=3e-8)


def test_the_merged_wall_contact_is_smooth_across_a_node():
    """Sliding the disk across the node the push on the wall rises smoothly from the law
    beside it to 2^(2/q) of it on the node, and never below the law."""
    from multiscale.ring._wall_contact import WALL_MERGE_Q
    from multiscale.ring.stiffness import Stiffness

    overlap = 2e-3
    law = Stiffness.default().k_pb_n_per_mm * overlap
    pushes = []
    for shift in np.linspace(-0.2, 0.2, 81):
        model, x, axis, _ = _disk_beside_the_node(Ring(), overlap, shift)
        pushes.append(_outer_push(model, x, axis)[0] / law)
    pushes = np.array(pushes)
    top = 2.0 ** (2.0 / WALL_MERGE_Q)
    assert pushes.max() == pytest.approx(top, rel=1e-9)
    np.testing.assert_allclose(pushes[[0, -1]], 1.0, rtol=1e-9)
    assert np.all(pushes >= 1.0 - 1e-9)
    # steps of 5 um against a blend some 40 um wide: none jumps by much of the rise
    assert np.abs(np.diff(pushes)).max() < 0.3 * (top - 1.0)


# ------------------------------------------------------------------ mesh refinement
def _empty_cell(scale, mesh_dir, pressure_mpa=0.0035):
    """The cell's walls alone under ``pressure_mpa`` (the disk's dofs held, no contacts) on
    the coarse mesh with every size times ``scale``: the outer face's mean inward
    displacement (mm) and the cavity's area change (mm^2), and the unknowns. Linear: one
    solve."""
    from multiscale.fem.solver import NewtonOptions, solve

    centre, _ = symmetric_disk()
    sizes = {name: value * scale for name, value in COARSE.items()}
    cell = build_cell(CellSetup([centre], [10.0], symmetric=True, **sizes), mesh_dir=mesh_dir)
    model = cell.model
    model.contacts.clear()  # this model only: the walls alone
    held = np.concatenate([cell.hubs[i] for i in cell.corner_hubs])
    fixed = np.concatenate([model.node_dofs(held), cell.disk_dofs])
    load = cell.pressure_forces(pressure_mpa)
    step = solve(model, [1.0], fixed, lambda _: np.zeros(len(fixed)), lambda _: load,
                 NewtonOptions(rtol=1e-10))[0]
    return (cell.inward_displacement(step.u), cell.cavity_area(step.u) - cell.cavity_area(),
            model.n_dofs - len(fixed))


def _check_refinement(scales, tmp_path, smallest_order):
    rows = np.array([_empty_cell(s, tmp_path)[:2] for s in scales])
    steps = np.abs(np.diff(rows, axis=0))
    orders = np.log2(steps[:-1] / steps[1:])
    print(f"walls alone at 0.0035 MPa, sizes x {scales}: inward {rows[:, 0]} mm, area change "
          f"{rows[:, 1]} mm^2; observed orders {orders.T.tolist()}")
    # a conforming displacement FEM is too stiff, and less so on a finer mesh: the
    # compliance (the load's work-conjugate, P h L x the inward displacement) grows
    assert np.all(np.diff(rows[:, 0]) > 0.0)
    # and the changes fall faster than the mesh size (P1: h^2 for the compliance)
    assert np.all(orders > smallest_order)
    return orders


def test_the_walls_converge_under_mesh_refinement(tmp_path):
    # measured: inward 0.017904, 0.018692, 0.019021 mm (changes 7.9e-4, 3.3e-4: order 1.26),
    # area change -1.138, -1.192, -1.214 mm^2 (order 1.29)
    _check_refinement([2.0, 1.0, 0.5], tmp_path, smallest_order=1.0)


@pytest.mark.slow
def test_the_walls_converge_at_second_order(tmp_path):
    # measured: ... 0.019114 mm at x 0.25 (135 650 unknowns): orders 1.26, 1.82 (inward),
    # 1.29, 1.82 (area change): the asymptotic h^2 of P1 for the compliance
    orders = _check_refinement([2.0, 1.0, 0.5, 0.25], tmp_path, smallest_order=1.0)
    assert np.all((orders[-1] > 1.5) & (orders[-1] < 2.5))
