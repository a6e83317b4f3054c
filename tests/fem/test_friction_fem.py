"""Coulomb penalty friction of the FEM contact (multiscale.fem.contact): stick below the
limit, mu N at it, the Coulomb inequality node by node, mu = 0 exactly frictionless,
the slip history, and action = reaction between slave and master.

A 10 x 5 mm PLA block (10 mm tall, structured mesh, no gmsh) pressed with N = 100 N on a
rigid plate (or on a second block, node to segment), then pushed sideways. Tolerances:

- ``RTOL`` (1e-6) is the solver's criterion: the free residual is below rtol x (the
  larger of the applied forces and the reactions), so a sum of contact forces balances
  the loads to that;
- the return mapping sets a sliding node's force to mu F_N in floating point, so the
  Coulomb inequality holds to round-off (``ROUNDOFF``, 1e-12 relative);
- in stick the slip is the penalty spring's stretch f / k_t <= mu g_N / kappa (g_N the
  penetration), i.e. penalty-size.
"""

import numpy as np
import pytest
from skfem import MeshTri

from multiscale.errors import ParameterError
from multiscale.fem.contact import NodeToPlate, NodeToSegment
from multiscale.fem.materials import Material
from multiscale.fem.meshing import FemMesh
from multiscale.fem.solver import Model, NewtonOptions, Part, solve

WIDTH, HEIGHT, H = 10.0, 5.0, 10.0  # mm
NORMAL_N, MU = 100.0, 0.3
RTOL = NewtonOptions().rtol
ROUNDOFF = 1e-12


def _grid(x0, x1, y0, y1, nx, ny):
    mesh = MeshTri.init_tensor(np.linspace(x0, x1, nx + 1), np.linspace(y0, y1, ny + 1))
    return mesh.p, mesh.t


def _plate_block(friction=None, poisson_ratio=0.0):
    """The block on a rigid plate at y = 0 (the plate's translation held)."""
    p, t = _grid(-WIDTH / 2, WIDTH / 2, 0.0, HEIGHT, 10, 5)
    mesh = MeshTri(p, t).with_subdomains({"body": lambda x: np.ones(x.shape[1], bool)})
    fem_mesh = FemMesh(mesh, "block", {})
    material = Material(poisson_ratio=poisson_ratio)
    model = Model(fem_mesh, [Part("body", material)], H, n_extra=1)
    facets = mesh.facets[:, mesh.boundary_facets()]
    bottom = facets[:, np.all(np.abs(mesh.p[1, facets]) < 1e-9, axis=0)].T
    kwargs = {} if friction is None else {"friction": friction}
    contact = NodeToPlate(model.points, model.nodal_dofs, bottom, material.youngs_modulus_mpa,
                          H, [0.0, 0.0], [0.0, 1.0], model.n_u, model.n_dofs, **kwargs)
    model.add_contact(contact)
    top = np.flatnonzero(np.abs(mesh.p[1] - HEIGHT) < 1e-9)
    return model, contact, top


def _stacked_blocks(friction=None):
    """The block (slave, bottom face) on a wider block (master, top face), whose bottom
    is held; non-matching meshes (1 mm and 1.6 mm at the interface)."""
    p1, t1 = _grid(-WIDTH / 2, WIDTH / 2, 0.0, HEIGHT, 10, 5)
    p2, t2 = _grid(-8.0, 8.0, -4.0, 0.0, 10, 4)
    n1 = p1.shape[1]
    mesh = MeshTri(np.hstack([p1, p2]), np.hstack([t1, t2 + n1]))
    mesh = mesh.with_subdomains({"upper": lambda x: x[1] > 0.0, "lower": lambda x: x[1] < 0.0})
    fem_mesh = FemMesh(mesh, "stacked", {})
    material = Material(poisson_ratio=0.0)
    model = Model(fem_mesh, [Part("upper", material), Part("lower", material)], H)
    boundary = mesh.boundary_facets()
    facets = mesh.facets[:, boundary]
    on_interface = np.all(np.abs(mesh.p[1, facets]) < 1e-9, axis=0)
    in_upper = np.all(facets < n1, axis=0)
    slave = facets[:, on_interface & in_upper].T
    master_facets = boundary[on_interface & ~in_upper]
    master = mesh.facets[:, master_facets].T
    inside = mesh.p[:, mesh.t[:, mesh.f2t[0, master_facets]]].mean(axis=1).T
    kwargs = {} if friction is None else {"friction": friction}
    contact = NodeToSegment(model.points, model.nodal_dofs, slave, master, inside,
                            material.youngs_modulus_mpa, H, model.n_dofs, **kwargs)
    model.add_contact(contact)
    top = np.flatnonzero(np.abs(mesh.p[1] - HEIGHT) < 1e-9)
    held = np.flatnonzero(np.abs(mesh.p[1] + 4.0) < 1e-9)
    return model, contact, top, held


def _push(model, top, held_dofs, shifts_mm, press_steps=2, options=None, timings=None):
    """Press the top with NORMAL_N (dead load, ``press_steps`` steps, top's x held at 0),
    then move the top's x through ``shifts_mm``, solved with ``options`` (default plain
    Newton). Returns the StepResults."""
    top_x, top_y = model.node_dofs(top, 0), model.node_dofs(top, 1)
    fixed = np.concatenate([held_dofs, top_x]).astype(int)
    loads = np.arange(1, press_steps + len(shifts_mm) + 1, dtype=float)
    path = np.concatenate([np.zeros(press_steps + 1), shifts_mm])

    def prescribed(load):
        return np.concatenate([np.zeros(len(held_dofs)), np.full(len(top_x), path[int(load)])])

    def external(load):
        f = np.zeros(model.n_dofs)
        f[top_y] = -NORMAL_N * min(load / press_steps, 1.0) / len(top)
        return f

    if options is None:
        return solve(model, loads, fixed, prescribed, external)
    return solve(model, loads, fixed, prescribed, external, options, timings=timings)


def _tangential_total(model, state):
    """The friction's resultant on the slave body along x, N (its nodal forces summed)."""
    forces = state.friction_forces()
    return float(forces[model.node_dofs(state.nodes, 0)].sum())


def _pressed_then_pushed(model, top, push, options=None):
    """The plate block pressed with NORMAL_N (load 1), then pushed along x by ``push``
    (load 2), dead loads on its top, the plate's dof held: the two StepResults."""
    top_x, top_y = model.node_dofs(top, 0), model.node_dofs(top, 1)

    def external(load):
        f = np.zeros(model.n_dofs)
        f[top_y] = -NORMAL_N * min(load, 1.0) / len(top)
        f[top_x] = push * max(load - 1.0, 0.0) / len(top)
        return f

    extra = () if options is None else (options,)
    return solve(model, [1.0, 2.0], [model.n_u], lambda load: np.zeros(1), external, *extra)


def test_below_mu_n_the_block_sticks_and_slips_only_by_the_penalty():
    model, contact, top = _plate_block(MU)
    top_x = model.node_dofs(top, 0)
    push = 0.5 * MU * NORMAL_N
    pressed, pushed = _pressed_then_pushed(model, top, push)
    state = pushed.contacts[0]
    assert state.stick.all()
    # the friction holds the push (the solver's tolerance)
    assert _tangential_total(model, state) == pytest.approx(-push, abs=RTOL * 2 * NORMAL_N)
    assert state.total_force == pytest.approx(NORMAL_N, rel=2 * RTOL)
    # the slip is the springs' stretch, and that is penalty-size: <= mu g_N / kappa
    bottom_x = model.node_dofs(contact.nodes, 0)
    slip = np.abs(pushed.u[bottom_x] - pressed.u[bottom_x])
    stretch = np.abs(state.tangential_force - pressed.contacts[0].tangential_force) \
        / state.tangential_stiffness
    np.testing.assert_allclose(slip, stretch, rtol=1e-6, atol=1e-12)
    assert slip.max() <= MU * state.penetration.max() / contact.tangential_factor
    top_shift = float(np.mean(pushed.u[top_x] - pressed.u[top_x]))
    assert slip.max() < 1e-3 * top_shift  # the block shears, its base stays put


@pytest.mark.parametrize("poisson_ratio", [0.0, 0.35])
def test_at_the_limit_the_friction_is_mu_n_and_coulomb_holds_node_by_node(poisson_ratio):
    model, contact, top = _plate_block(MU, poisson_ratio)
    results = _push(model, top, [model.n_u], np.linspace(5e-4, 3e-3, 6))
    for step in results:
        state = step.contacts[0]
        limit = MU * state.forces
        assert np.all(np.abs(state.tangential_force) <= limit * (1.0 + ROUNDOFF))
    state = results[-1].contacts[0]
    assert not (state.stick & (state.forces > 0.0)).any()  # the base slides (or lifts)
    assert state.total_force == pytest.approx(NORMAL_N, rel=2 * RTOL)
    reaction = float(results[-1].reactions[model.node_dofs(top, 0)].sum())
    assert reaction == pytest.approx(MU * NORMAL_N, rel=2 * RTOL)
    assert -_tangential_total(model, state) == pytest.approx(MU * state.total_force,
                                                             rel=ROUNDOFF)
    assert max(s.iterations for s in results) <= 8  # the consistent tangent


def test_mu_zero_is_the_frictionless_contact_bit_for_bit():
    shifts = np.linspace(5e-4, 3e-3, 3)
    runs = []
    for friction in (None, 0.0):
        model, _, top = _plate_block(friction, poisson_ratio=0.35)
        runs.append(_push(model, top, [model.n_u], shifts))
    for a, b in zip(*runs, strict=True):
        np.testing.assert_array_equal(a.u, b.u)
        np.testing.assert_array_equal(a.reactions, b.reactions)
        assert a.iterations == b.iterations
        assert b.contacts[0].tangential_jacobian is None
    runs = []
    for friction in (None, 0.0):
        model, _, top, held = _stacked_blocks(friction)
        runs.append(_push(model, top, model.node_dofs(held), shifts))
    for a, b in zip(*runs, strict=True):
        np.testing.assert_array_equal(a.u, b.u)
        np.testing.assert_array_equal(a.reactions, b.reactions)
        np.testing.assert_array_equal(a.contacts[0].pairing, b.contacts[0].pairing)
    with pytest.raises(ParameterError, match="friction must be >= 0"):
        _plate_block(-0.1)


def test_unloading_after_sliding_leaves_a_residual_tangential_state():
    """Push until the base slides, then bring the top back to x = 0: with friction the
    base stays where it slid and the springs keep a force (path dependence); without,
    the block comes back to the pressed state."""
    shifts = np.concatenate([np.linspace(5e-4, 3e-3, 6), np.linspace(2.5e-3, 0.0, 6)])
    model, contact, top = _plate_block(MU)
    results = _push(model, top, [model.n_u], shifts)
    pressed, back = results[1], results[-1]
    bottom_x = model.node_dofs(contact.nodes, 0)
    slid = np.abs(back.u[bottom_x] - pressed.u[bottom_x])
    state = back.contacts[0]
    stretch = MU * state.penetration.max() / contact.tangential_factor
    assert slid.min() > 100 * stretch  # a permanent slip, not a penalty stretch
    assert abs(_tangential_total(model, state)) > 0.01 * MU * NORMAL_N
    assert np.abs(state.tangential_force).max() > 0.01 * MU * state.forces.max()

    model, contact, top = _plate_block(0.0)
    frictionless = _push(model, top, [model.n_u], shifts)
    np.testing.assert_allclose(frictionless[-1].u, frictionless[1].u,
                               atol=1e-6 * np.abs(frictionless[1].u).max())


def test_friction_on_slave_and_master_sums_to_zero_and_slides_at_mu_n():
    model, contact, top, held = _stacked_blocks(MU)
    results = _push(model, top, model.node_dofs(held), np.linspace(1e-3, 6e-3, 6))
    for step in results:
        state = step.contacts[0]
        forces = state.friction_forces().reshape(-1)
        per_axis = [forces[model.nodal_dofs[c]] for c in (0, 1)]
        for component in per_axis:
            scale = np.abs(component).sum()
            assert abs(component.sum()) <= ROUNDOFF * max(scale, 1.0)
        assert np.all(np.abs(state.tangential_force) <= MU * state.forces * (1 + ROUNDOFF))
    state = results[-1].contacts[0]
    assert not (state.stick & (state.forces > 0.0)).any()
    assert abs(state.total_tangential_force) == pytest.approx(MU * state.total_force,
                                                              rel=ROUNDOFF)
    # along x the top's reaction is mu N up to the master face's turn (its tangents' y
    # component: normal and friction forces both tilt) and the solver's tolerance
    reaction = float(results[-1].reactions[model.node_dofs(top, 0)].sum())
    tilt = float(np.abs(state.direction[:, 1]).max())
    assert abs(reaction - MU * NORMAL_N) <= (1.0 + MU) * NORMAL_N * tilt \
        + 2 * RTOL * NORMAL_N
    assert tilt < 1e-3


def test_friction_refuses_the_damped_iteration():
    # (the condensed method takes friction: tests/fem/test_friction_condensed.py)
    model, _, top = _plate_block(MU)
    with pytest.raises(ParameterError, match="plain Newton"):
        solve(model, [1.0], [model.n_u], lambda load: np.zeros(1),
              lambda load: np.zeros(model.n_dofs), NewtonOptions(damping=1e-8))


COARSE = {"contact_size_mm": 0.1, "size_mm": 2.0, "wall_size_mm": 1.0, "hinge_size_mm": 0.2}


def test_the_cell_with_mu_zero_is_the_frictionless_cell_bit_for_bit():
    from multiscale.dem.packing import read_packings, shipped_packings
    from multiscale.fem.cell import (
        CELL_OPTIONS,
        CellSetup,
        _options,
        build_cell,
        pressure_ramp,
    )

    packing = read_packings(shipped_packings()["N7"])[0]
    curves = []
    for kwargs in ({}, {"friction": 0.0}):
        cell = build_cell(CellSetup(packing.positions_mm, 2 * packing.radii_mm, **COARSE,
                                    **kwargs))
        assert _options(cell, None) is CELL_OPTIONS
        curves.append(pressure_ramp(cell, [0.01], keep_fields=False))
    for name in ("inward_displacement_mm", "cavity_area_mm2", "hub_reaction_n"):
        np.testing.assert_array_equal(getattr(curves[0], name), getattr(curves[1], name))
    for key, value in curves[0].contact_forces_n.items():
        np.testing.assert_array_equal(value, curves[1].contact_forces_n[key])
    frictional = CellSetup(packing.positions_mm, 2 * packing.radii_mm, friction=0.3)
    assert frictional.wall_friction == 0.3
    with pytest.raises(ParameterError, match="wall_friction must be >= 0"):
        CellSetup(packing.positions_mm, 2 * packing.radii_mm, wall_friction=-1.0)
