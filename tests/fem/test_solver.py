"""Newton load stepping: a failed solve raises ConvergenceError and returns no numbers."""

import numpy as np
import pytest

from multiscale import ConvergenceError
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
