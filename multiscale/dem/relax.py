"""Compiled FIRE relaxation of disks among fixed walls.

The whole loop -- forces, :func:`multiscale.dem.fire.fire_update`, convergence
test -- runs in one numba function, so a relaxation costs no Python per step.
It is the hot path of the jamming protocol; :func:`multiscale.dem.fire.minimize`
is the readable reference it is tested against.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from multiscale._validate import finite_number, integer_at_least
from multiscale.dem.contacts import Potential, Walls, accumulate, prepare_system
from multiscale.dem.fire import FireParams, MinimizeResult, fire_update, max_force
from multiscale.errors import ParameterError

__all__ = ["natural_time_step", "relax_disks"]


@njit(cache=True)
def relax_kernel(pos, radii, nodes, segments, half_thickness, pp, pw, eps_pp, eps_pb, alpha,
                 fire_params, dt, force_tolerance, max_steps, forces):
    """FIRE-minimise ``pos`` in place; returns ``(energy, n_steps, status, max_force)``.

    ``status``: 0 converged, 1 step limit, 2 stuck (uphill limit). ``forces``
    (n, 2) receives the final forces.
    """
    v = np.zeros_like(pos)
    f_node = np.zeros_like(nodes)
    scalars = np.array([dt, fire_params[5]])
    counters = np.zeros(3, dtype=np.int64)
    forces[:] = 0.0
    energy = accumulate(pos, radii, nodes, segments, half_thickness, pp, pw, eps_pp, eps_pb,
                        alpha, forces, f_node)
    status = 1
    while True:
        fmax = max_force(forces)
        if fmax < force_tolerance:
            status = 0
            break
        if counters[2] >= max_steps:
            break
        if not fire_update(pos, v, forces, scalars, counters, fire_params):
            status = 2
            break
        forces[:] = 0.0
        energy = accumulate(pos, radii, nodes, segments, half_thickness, pp, pw, eps_pp,
                            eps_pb, alpha, forces, f_node)
    return energy, counters[2], status, max_force(forces)


def natural_time_step(radii, potential: Potential) -> float:
    """``1/omega`` of the stiffest linearised contact for unit masses.

    ``k_pp = eps_pp (alpha-1) / sigma^2``, ``k_pb = eps_pb (alpha-1) / R^2`` at unit
    overlap scale; FIRE's ``dt`` is given in this unit.
    """
    r = float(np.min(radii))
    k = max(potential.eps_pp / (2.0 * r) ** 2, potential.eps_pb / r**2) * (potential.alpha - 1)
    return 1.0 / np.sqrt(k)


_STATUS = ("converged", "max_steps", "stuck")


def relax_disks(positions, radii, walls: Walls | None, potential: Potential,
                params: FireParams = FireParams(), force_tolerance: float = 1e-12,
                max_steps: int = 1_000_000, pp_pairs=None, pw_pairs=None) -> MinimizeResult:
    """Relax disks among fixed walls with the compiled FIRE 2.0 loop.

    Parameters
    ----------
    positions : (n, 2) array
    radii : (n,) array
    walls : Walls or None
    potential : Potential
    params : FireParams
        ``params.dt`` is in units of :func:`natural_time_step`.
    force_tolerance : float
        On the largest force on a disk, in the units of ``eps / length``.
    max_steps : int
    pp_pairs, pw_pairs : int arrays, optional
        Candidate pairs (all by default).
    """
    tol = finite_number("force_tolerance", force_tolerance)
    if tol <= 0.0:
        raise ParameterError(f"force_tolerance must be > 0, got {tol!r}")
    max_steps = integer_at_least("max_steps", max_steps, 0)
    pos, radii, walls, pp, pw = prepare_system(positions, radii, walls, pp_pairs, pw_pairs)
    pos = pos.copy()
    dt = params.dt * natural_time_step(radii, potential)
    forces = np.zeros_like(pos)
    energy, n_steps, status, fmax = relax_kernel(
        pos, radii, walls.nodes, walls.segments, 0.5 * walls.thickness, pp, pw,
        potential.eps_pp, potential.eps_pb, potential.alpha, params.kernel_array(dt), dt, tol,
        max_steps, forces)
    return MinimizeResult(pos, float(energy), forces, status == 0, int(n_steps), float(fmax),
                          _STATUS[status])
