"""Compiled FIRE relaxation of disks among fixed walls.

:func:`relax_kernel` is the shared FIRE 2.0 loop
(:func:`multiscale.dem.fire.fire_loop`) over a
:class:`multiscale.dem.contacts.DiskSystem`, so a relaxation costs no Python
per step. It is the hot path of the jamming protocol
(:mod:`multiscale.dem._jamming_kernel` calls it); :func:`multiscale.dem.fire.minimize`
is the readable reference it is tested against.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from multiscale._validate import finite_number, integer_at_least
from multiscale.dem.contacts import Potential, Walls, accumulate, disk_system, prepare_system
from multiscale.dem.fire import STATUS_NAMES, FireParams, MinimizeResult, fire_loop
from multiscale.errors import ParameterError

__all__ = ["natural_time_step", "relax_disks"]


@njit(cache=True)
def relax_kernel(system, pos, v, forces, scalars, params, force_tolerance, max_steps):
    """FIRE 2.0 on the disks of ``system`` (a DiskSystem), in place; a FireRun.

    See :func:`multiscale.dem.fire.fire_loop` for the arguments.
    """
    return fire_loop(accumulate, system, pos, v, forces, scalars, params, force_tolerance,
                     max_steps)


def natural_time_step(radii, potential: Potential) -> float:
    """``1/omega`` of the stiffest linearised contact for unit masses.

    ``k_pp = eps_pp (alpha-1) / sigma^2``, ``k_pb = eps_pb (alpha-1) / R^2`` at unit
    overlap scale; FIRE's ``dt`` is given in this unit.
    """
    r = float(np.min(radii))
    k = max(potential.eps_pp / (2.0 * r) ** 2, potential.eps_pb / r**2) * (potential.alpha - 1)
    return 1.0 / np.sqrt(k)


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
    run = relax_kernel(disk_system(radii, walls, potential, pp, pw), pos, np.zeros_like(pos),
                       forces, params.initial_scalars(dt), params.kernel_params(), tol,
                       max_steps)
    return MinimizeResult(pos, float(run.energy), forces, run.status == 0, int(run.n_steps),
                          float(run.max_force), STATUS_NAMES[run.status])
