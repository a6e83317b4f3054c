"""Newton load stepping: a failed solve raises ConvergenceError and returns no numbers;
the condensed contact method solves the same discrete problem with one factorisation."""

import numpy as np
import pytest

from multiscale import ConvergenceError
from multiscale.dem.packing import read_packings, shipped_packings
from multiscale.errors import ParameterError
from multiscale.fem.cell import CELL_OPTIONS, CellSetup, build_cell, pressure_ramp
from multiscale.fem.experiments import ContactSetup, contact_curve, hinge_bend
from multiscale.fem.solver import NewtonOptions


def test_failed_newton_raises_with_the_load_step_and_the_residual(mesh_dir):
    options = NewtonOptions(max_iterations=1, max_cutbacks=0)
    with pytest.raises(ConvergenceError, match=r"load step 1 of 3 .*residual \d") as info:
        contact_curve(ContactSetup(), [5.0, 20.0, 50.0], options=options, mesh_dir=mesh_dir)
    assert "load 5" in str(info.value)


def test_failure_in_a_later_step_names_that_step(mesh_dir):
    # the hinge at a huge rotation: one Newton iteration per step cannot follow
    options = NewtonOptions(max_iterations=2, max_cutbacks=1)
    with pytest.raises(ConvergenceError, match="load step"):
        hinge_bend(max_rotation_rad=1.5, n_steps=3, options=options, mesh_dir=mesh_dir)


def test_converged_steps_report_their_iterations(mesh_dir):
    curve = contact_curve(ContactSetup(), [5.0, 10.0], mesh_dir=mesh_dir, keep_fields=False)
    assert np.all(curve.newton_iterations >= 1)
    assert np.all(curve.newton_iterations <= NewtonOptions().max_iterations)


# ----------------------------------------------------------------- condensed method
CONDENSED = NewtonOptions(method="condensed")


@pytest.mark.parametrize("case", ["disk-plates", "disk-disk", "disk-wall"])
def test_condensed_contact_gives_newtons_answer_with_one_factorisation(mesh_dir, case):
    """The same discrete problem: the contact experiments (a loaded rigid plate that
    touches nothing at first, floating half-disks) to the solver's tolerance."""
    forces = [5.0, 20.0, 50.0]
    newton = contact_curve(ContactSetup(case=case), forces, mesh_dir=mesh_dir,
                           keep_fields=False)
    condensed = contact_curve(ContactSetup(case=case), forces, options=CONDENSED,
                              mesh_dir=mesh_dir, keep_fields=False)
    for name in ("approach_mm", "half_width_mm", "peak_pressure_mpa"):
        np.testing.assert_allclose(getattr(condensed, name), getattr(newton, name),
                                   rtol=2e-6, err_msg=name)
    # once per body (the half-disks, the rigid plate), against one per Newton iteration
    assert condensed.timings.factorisations <= 3
    assert newton.timings.factorisations == int(newton.newton_iterations.sum()) > 10


def test_condensed_method_follows_prescribed_displacements_without_contacts(mesh_dir):
    """The wall pulled by its end (no contact, no floating body): Newton's stiffness."""
    from multiscale.fem.experiments import wall_pull
    newton = wall_pull(mesh_dir=mesh_dir)
    condensed = wall_pull(mesh_dir=mesh_dir, options=CONDENSED)
    assert condensed.stiffness == pytest.approx(newton.stiffness, rel=1e-9)


def test_condensed_method_refuses_a_nonlinear_law(mesh_dir):
    with pytest.raises(ParameterError, match="linear parts"):
        hinge_bend(max_rotation_rad=0.05, n_steps=1, options=CONDENSED, mesh_dir=mesh_dir)


def test_unknown_method_raises():
    with pytest.raises(ParameterError, match="method must be one of newton, condensed"):
        NewtonOptions(method="lu")
    with pytest.raises(ParameterError, match="working_gap_mm"):
        NewtonOptions(working_gap_mm=0.0)


COARSE = {"contact_size_mm": 0.1, "size_mm": 2.0, "wall_size_mm": 1.0, "hinge_size_mm": 0.2}


@pytest.fixture(scope="module")
def seven(tmp_path_factory):
    packing = read_packings(shipped_packings()["N7"])[0]
    return build_cell(CellSetup(packing.positions_mm, 2.0 * packing.radii_mm, **COARSE),
                      mesh_dir=tmp_path_factory.mktemp("cell7"))


def _answer(curve):
    return np.concatenate([curve.inward_displacement_mm, curve.area_strain,
                           np.array(list(curve.contact_forces_n.values())).ravel()])


def test_the_cell_ramp_factorises_the_stiffness_once(seven):
    """K is factorised once per ramp, body by body (7 disks, and the walls in the 4
    pieces between the held corner hubs), however many steps and iterations follow."""
    assert CELL_OPTIONS.method == "condensed"
    one = pressure_ramp(seven, [0.005], keep_fields=False)
    curve = pressure_ramp(seven, [0.005, 0.01, 0.02], keep_fields=False)
    assert one.timings.factorisations == curve.timings.factorisations == 7 + 4
    assert curve.timings.iterations > one.timings.iterations >= 1
    assert np.all(curve.newton_iterations >= 1) and curve.newton_iterations.max() <= 10
    # the flexibility's columns: at most two per dof of the contact nodes, no more
    contact_dofs = sum(2 * (len(c.nodes) + len(np.unique(c.master)))
                       for c in seven.model.contacts)
    assert curve.timings.solves < contact_dofs


@pytest.mark.slow
def test_the_cell_ramp_gives_the_damped_iterations_answer(seven):
    """The N7 cell (coarse mesh) at 0.01 and 0.02 MPa: the condensed method against the
    damped Newton iteration the cell used before it (154 factorisations)."""
    damped = NewtonOptions(damping=1e-8, max_iterations=150, max_gap_change_mm=0.5)
    reference = _answer(pressure_ramp(seven, [0.01, 0.02], options=damped,
                                      keep_fields=False))
    answer = _answer(pressure_ramp(seven, [0.01, 0.02], keep_fields=False))
    np.testing.assert_allclose(answer, reference, rtol=1e-4, atol=1e-5 * reference.max())
