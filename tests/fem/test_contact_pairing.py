"""Node-to-segment contact at a vertex of the master polygon: a pairing that cycles
between the vertex's two edges is held, and the step converges (disk-disk at the
disk diameters whose calibration once failed; their meshes are in meshes/reference,
so that gmsh cannot change them)."""

import numpy as np
import pytest
import scipy.sparse.linalg as spla

from multiscale.fem.calibrate import CalibrationConfig
from multiscale.fem.experiments import _contact_model, _mesh
from multiscale.fem.solver import Timings, solve
from multiscale.geometry import Ring

#: Disk diameters (mm) of the ring's calibration where Newton's method cycled at 50 N.
CYCLING = (40.342109382083095, 10.0)


def _nearest_edge_residual(model, u, external):
    """Residual and tangent with every node on its nearest edge (no pairing held)."""
    force, tangent = model.internal(u)
    for state in model.contact_states(u):
        force, tangent = force + state.residual(), tangent + state.tangent()
    return force - external, tangent


@pytest.mark.parametrize("diameter_mm", CYCLING)
def test_disk_disk_converges_where_the_pairing_cycled(diameter_mm, mesh_dir):
    config = CalibrationConfig.for_ring(Ring(), diameter_mm)
    setup, forces = config.setup("disk-disk"), config.forces_n
    model, plate, fixed, approach = _contact_model(
        setup, _mesh(setup, setup.contact_size(forces[0]), mesh_dir))
    free = np.setdiff1d(np.arange(model.n_dofs), fixed)

    def external(force):
        f = np.zeros(model.n_dofs)
        f[plate] = force / 2.0  # the modelled half
        return f

    timings = Timings()
    steps = solve(model, forces, fixed, lambda force: np.zeros(len(fixed)), external,
                  timings=timings)
    assert timings.held_pairings >= 1, "the mesh no longer cycles: the test tests nothing"
    delta = np.array([approach(s.u) for s in steps])
    assert np.all(np.diff(delta) > 0.0)
    assert steps[-1].contacts[1].total_force == pytest.approx(forces[-1] / 2.0, rel=1e-6)
    last = steps[-1]
    residual, tangent = _nearest_edge_residual(model, last.u, external(last.load))
    # with the nearest edges the held state is out of balance by the jump of the nodes'
    # force directions at the vertices: above the Newton tolerance (1e-6 of the load),
    # which is why the iterations cycled, but far below the load
    assert np.linalg.norm(residual[free]) < 1e-4 * last.load / 2.0
    # and a Newton step of the nearest-edge problem (one step of the cycle) moves the
    # approach by a negligible fraction: the held equilibrium is the cycle's centre
    u = last.u.copy()
    u[free] -= spla.spsolve(tangent[free][:, free].tocsc(), residual[free])
    assert abs(approach(u) / delta[-1] - 1.0) < 1e-7
