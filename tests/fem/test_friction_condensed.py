"""Coulomb penalty friction in the condensed contact method (multiscale.fem._condensed_friction):
the same answer as plain Newton on the blocks of test_friction_fem.py, and the 7-disk
cell's pressure ramp with friction: converged, Coulomb node by node, action = reaction,
and the frictionless answer as mu -> 0.

Tolerances: both solvers stop at the residual criterion ``RTOL`` x (the larger of the
loads and the reactions), so two answers differ by that residual's response: the
displacements by ``AGREE`` x their size, the forces by ``AGREE`` x the load (measured:
2.4e-7 and 9e-8 on the blocks); Coulomb's inequality holds to round-off (the return
mapping sets a sliding force to mu F_N in floating point).
"""

import numpy as np
import pytest

from multiscale.fem.solver import NewtonOptions, Timings

from .test_friction_fem import (
    MU,
    NORMAL_N,
    RTOL,
    _plate_block,
    _pressed_then_pushed,
    _stacked_blocks,
)
from .test_friction_fem import _push as push

CONDENSED = NewtonOptions(method="condensed")
AGREE = 20 * RTOL
ROUNDOFF = 1e-12
COARSE = {"contact_size_mm": 0.1, "size_mm": 2.0, "wall_size_mm": 1.0, "hinge_size_mm": 0.2}
PRESSURES = [0.01, 0.02]


def _push(model, top, held_dofs, shifts_mm, options, timings=None, press_steps=2):
    """test_friction_fem._push with ``options``."""
    return push(model, top, held_dofs, shifts_mm, press_steps, options, timings)


def _blocks(case):
    if case == "plate":
        model, contact, top = _plate_block(MU, poisson_ratio=0.35)
        return model, top, np.array([model.n_u])
    model, contact, top, held = _stacked_blocks(MU)
    return model, top, model.node_dofs(held)


@pytest.mark.parametrize("case", ["plate", "stacked"])
def test_condensed_friction_gives_plain_newtons_answer_on_the_blocks(case):
    """Pressed, then pushed by displacement through stick into sliding (and the stacked
    blocks' non-matching meshes, node to segment)."""
    shifts = np.linspace(5e-4, 3e-3, 6) if case == "plate" else np.linspace(1e-3, 6e-3, 6)
    runs = []
    for options in (NewtonOptions(), CONDENSED):
        model, top, held = _blocks(case)
        timings = Timings()
        runs.append(_push(model, top, held, shifts, options, timings))
    assert timings.factorisations <= 2  # once per body
    assert timings.fixed_point_iterations >= 1
    sliding = 0
    for newton, condensed in zip(*runs, strict=True):
        size = np.abs(newton.u).max()
        np.testing.assert_allclose(condensed.u, newton.u, rtol=0.0, atol=AGREE * size)
        a, b = newton.contacts[0], condensed.contacts[0]
        np.testing.assert_allclose(b.forces, a.forces, rtol=0.0, atol=AGREE * NORMAL_N)
        np.testing.assert_allclose(b.tangential_force, a.tangential_force, rtol=0.0,
                                   atol=AGREE * NORMAL_N)
        top_x = model.node_dofs(top, 0)  # the push's reaction (the condensed method's
        # reactions are the bodies' forces, without the contacts' on held dofs)
        assert condensed.reactions[top_x].sum() == pytest.approx(
            newton.reactions[top_x].sum(), abs=AGREE * NORMAL_N)
        assert np.all(np.abs(b.tangential_force) <= MU * b.forces * (1.0 + ROUNDOFF))
        sliding += int(np.count_nonzero(~b.stick & (b.forces > 0.0)))
    state = runs[1][-1].contacts[0]
    assert not (state.stick & (state.forces > 0.0)).any()  # the base slides at the end
    assert abs(state.total_tangential_force) == pytest.approx(MU * state.total_force,
                                                              rel=ROUNDOFF)
    assert sliding > 0


def test_a_floating_block_pushed_below_mu_n_sticks():
    """The block on the plate held by nothing but its contact: friction alone holds the
    sideways push (a rigid mode of the small problem that only sticking nodes hold)."""
    model, contact, top = _plate_block(MU)
    push = 0.5 * MU * NORMAL_N
    runs = [_pressed_then_pushed(model, top, push, options)
            for options in (NewtonOptions(), CONDENSED)]
    newton, condensed = runs[0][-1], runs[1][-1]
    state = condensed.contacts[0]
    assert state.stick[state.forces > 0.0].all()
    friction = state.friction_forces()[model.node_dofs(state.nodes, 0)].sum()
    assert friction == pytest.approx(-push, abs=RTOL * 2 * NORMAL_N)
    np.testing.assert_allclose(condensed.u, newton.u, rtol=0.0,
                               atol=AGREE * np.abs(newton.u).max())


# ------------------------------------------------------------------ the cell


def _cell(friction, mesh_dir):
    from multiscale.dem.packing import read_packings, shipped_packings
    from multiscale.fem.cell import CellSetup, build_cell

    packing = read_packings(shipped_packings()["N7"])[0]
    return build_cell(CellSetup(packing.positions_mm, 2 * packing.radii_mm,
                                friction=friction, **COARSE), mesh_dir=mesh_dir)


def _answer(curve):
    return np.concatenate([curve.inward_displacement_mm, curve.area_strain,
                           np.array(list(curve.contact_forces_n.values())).ravel()])


@pytest.fixture(scope="module")
def mesh_dir(tmp_path_factory):
    return tmp_path_factory.mktemp("cell7_friction")


@pytest.fixture(scope="module")
def frictional(mesh_dir):
    from multiscale.fem.cell import pressure_ramp

    cell = _cell(MU, mesh_dir)
    return cell, pressure_ramp(cell, PRESSURES)


@pytest.fixture(scope="module")
def frictionless(mesh_dir):
    from multiscale.fem.cell import pressure_ramp

    return pressure_ramp(_cell(0.0, mesh_dir), PRESSURES, keep_fields=False)


def _last_states(cell, curve):
    """The contacts' states at the last step (evaluated at its converged state, where the
    committed history is that state's: the converged forces)."""
    model = cell.model
    u = np.zeros(model.n_dofs)
    u[model.nodal_dofs.T] = curve.fields.displacement[-1]
    return u, [contact.evaluate(u) for contact in model.contacts]


def test_the_frictional_cell_ramp_converges_with_the_condensed_method(frictional):
    from multiscale.fem.cell import CELL_OPTIONS, _options

    cell, curve = frictional
    assert _options(cell, None) is CELL_OPTIONS
    assert np.all(curve.newton_iterations >= 1)
    assert curve.timings.factorisations == 11  # once per body, as without friction
    assert curve.timings.fixed_point_iterations >= len(PRESSURES)
    assert 0.0 < curve.area_strain[0] < curve.area_strain[1]
    forces = np.array(list(curve.contact_forces_n.values()))
    assert np.all(forces >= 0.0) and forces[:, -1].max() > 0.1


def test_the_cell_satisfies_coulomb_node_by_node(frictional):
    cell, curve = frictional
    _, states = _last_states(cell, curve)
    loaded = sliding = 0
    for state in states:
        assert np.all(np.abs(state.tangential_force)
                      <= MU * state.forces * (1.0 + ROUNDOFF))
        assert np.all(state.tangential_force[state.forces == 0.0] == 0.0)  # open: none
        slide = ~state.stick & (state.forces > 0.0)
        np.testing.assert_allclose(np.abs(state.tangential_force[slide]),
                                   MU * state.forces[slide], rtol=ROUNDOFF)
        loaded += int(np.count_nonzero(state.forces > 0.0))
        sliding += int(np.count_nonzero(slide))
    # friction acts: nodes carry tangential forces, some at the limit
    assert loaded > 0
    assert max(np.abs(s.tangential_force).max() for s in states) > 0.01


def test_the_cell_friction_acts_equally_on_both_bodies(frictional):
    cell, curve = frictional
    model = cell.model
    _, states = _last_states(cell, curve)
    for contact, state in zip(model.contacts, states, strict=True):
        forces = state.friction_forces()
        slave = [forces[model.nodal_dofs[c, contact.nodes]].sum() for c in (0, 1)]
        master = [forces[model.nodal_dofs[c, np.unique(contact.master)]].sum()
                  for c in (0, 1)]
        scale = np.abs(forces).sum()
        np.testing.assert_allclose(np.add(slave, master), 0.0,
                                   atol=ROUNDOFF * max(scale, 1.0))


def test_the_cell_with_small_mu_approaches_the_frictionless_cell(mesh_dir, frictional,
                                                                  frictionless):
    from multiscale.fem.cell import pressure_ramp

    reference = _answer(frictionless)
    distances = [np.abs(_answer(frictional[1]) - reference).max()]
    for mu in (1e-2, 1e-6):
        curve = pressure_ramp(_cell(mu, mesh_dir), PRESSURES, keep_fields=False)
        distances.append(np.abs(_answer(curve) - reference).max())
    assert distances[0] > distances[1] > distances[2]
    # at mu = 1e-6 the friction forces are 1e-6 of the normal ones: the answers agree to
    # the solvers' tolerance (the contact forces, the largest entries, to AGREE)
    assert distances[2] <= AGREE * np.abs(reference).max()


def test_the_frictional_cell_shears(mesh_dir):
    """The shear ramp at a held pressure converges with friction (coarse N7, measured:
    1.674 N at 0.02 mm against 1.515 N frictionless)."""
    from multiscale.fem.cell import shear_ramp

    curve = shear_ramp(_cell(MU, mesh_dir), [0.005, 0.01, 0.02], pressure_mpa=0.01,
                       preload_steps=2, keep_fields=False)
    assert np.all(curve.newton_iterations >= 1)
    force = curve.shear_force_n[2:]  # the sheared steps
    assert np.all(np.diff(force) > 0.0) and force[-1] > 0.0
