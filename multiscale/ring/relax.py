"""Relaxation of the ring under one load: the compiled FIRE 2.0 loop, run in checked chunks.

:func:`relax` minimises the total potential of a :class:`multiscale.ring.model.RingModel`
(also bound as :meth:`RingModel.relax`) from a state until the largest force on a node or
disk is below a tolerance, and returns a :class:`Relaxation`.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from multiscale._validate import positive_length
from multiscale.dem.fire import FireParams
from multiscale.errors import ConvergenceError, ParameterError
from multiscale.ring import _kernels as kern
from multiscale.ring.friction import FrictionState, advance
from multiscale.ring.loads import NO_LOAD, KernelLoad

if TYPE_CHECKING:
    from multiscale.ring.model import RingModel

__all__ = ["BEAM_DT_MAX", "FORCE_TOLERANCE_N", "Relaxation", "fire_params", "relax"]

log = logging.getLogger(__name__)

#: Default force tolerance (N) on the largest force on a node or disk.
FORCE_TOLERANCE_N = 1e-6


@dataclass(frozen=True, eq=False)
class Relaxation:
    """A converged minimisation.

    Attributes
    ----------
    x : (rows, 2) array
        Nodes, disk centres, then the disks' arc coordinates (with friction), mm.
    energy_nmm : float
        Total potential (internal energy plus load potentials), N mm.
    parts : (9,) array
        Its parts, named by :data:`multiscale.ring.model.PART_NAMES`, N mm.
    n_steps : int
        FIRE steps.
    max_force_n : float
        Largest force on a node or disk at the end, N.
    rebuilds : int
        Times the wall-contact list was made again during the run.
    history : FrictionState or None
        With friction: the history at ``x``, for the next step.
    friction_dissipated_nmm : float
        The work friction dissipated since the history the run started from, N mm.
    """

    x: np.ndarray
    energy_nmm: float
    parts: np.ndarray
    n_steps: int
    max_force_n: float
    rebuilds: int = 0
    history: FrictionState | None = None
    friction_dissipated_nmm: float = 0.0

    @property
    def internal_energy_nmm(self) -> float:
        """Stored elastic energy: wall segments, hinges, bending, contacts, the friction's
        springs, N mm."""
        return float(self.parts[: kern.PRESSURE].sum())


#: FIRE's largest step over 1/sqrt(the curvature bound) for the beam model: below 2, the
#: stability limit of the semi-implicit Euler step, where the bound holds (it counts 6
#: disk-disk, 3 disk-wall and 2 wall-wall contacts per point). The hinged-bar model keeps
#: the factor 1 (dt 0.1, factor 10) of its stored ramps; 1.8 converges the 7-particle
#: ring under the cord in 2.4 times fewer steps.
BEAM_DT_MAX = 1.8


#: With friction, FIRE's time scale is the largest curvature measured at the start of
#: each relaxation (power iteration on finite differences of the forces) times this
#: margin, if that is below the bound: the bound counts 6 disk-disk and 3 disk-wall
#: contacts per disk, each with its tangential spring (1 + 2 kappa times the normal
#: term), 17 times the measured curvature of the 7-particle ring in shear; a contact
#: that forms or stiffens within the step is covered by the margin, and a run that still
#: oscillates falls back to the safe step.
CURVATURE_MARGIN = 2.0
#: Power iterations of that measurement (a relative accuracy of a few per cent).
CURVATURE_ITERATIONS = 30


def curvature_rate(model: RingModel, system, x) -> float:
    """FIRE's curvature scale for ``model`` at ``x`` (N/mm per unit mass): the Gershgorin
    bound, or with friction ``CURVATURE_MARGIN`` times the largest curvature measured
    there if that is smaller."""
    bound = model.stiffest_rate()
    if not model.friction.active:
        return bound
    rng = np.random.default_rng(0)
    v = rng.normal(size=x.shape)
    step = 1e-7
    lam = 0.0
    fp, fm = np.zeros_like(x), np.zeros_like(x)
    for _ in range(CURVATURE_ITERATIONS):
        v /= np.linalg.norm(v)
        fp[:] = 0.0
        fm[:] = 0.0
        kern.ring_energy_forces(x + step * v, fp, *system)
        kern.ring_energy_forces(x - step * v, fm, *system)
        hv = (fm - fp) / (2.0 * step)
        lam = float(np.linalg.norm(hv))
        if lam == 0.0 or system.parts[kern.REBUILD]:
            return bound
        v = hv
    return min(bound, CURVATURE_MARGIN * lam)


#: FIRE's parameters of the hinged-bar model, and the fall-back of the beam model.
SAFE_FIRE = FireParams(dt=0.1, dt_max_factor=10.0)


def fire_params(model: RingModel) -> FireParams:
    """FIRE's parameters for ``model`` (time steps in units of 1/sqrt(its bound)).

    The beam model first tries the larger step :data:`BEAM_DT_MAX`; :func:`relax` falls
    back to :data:`SAFE_FIRE` if that does not converge.
    """
    if model.as_built.beams:
        return FireParams(dt=0.1, dt_max_factor=BEAM_DT_MAX / 0.1)
    return SAFE_FIRE


def relax(model: RingModel, x, load: KernelLoad = NO_LOAD,
          force_tolerance_n: float = FORCE_TOLERANCE_N,
          max_steps: int = 2_000_000, fire: FireParams | None = None,
          chunk: int = 50_000, where: str = "",
          history: FrictionState | None = None) -> Relaxation:
    """FIRE-minimise from ``x`` under ``load`` until every force is below the tolerance.

    Runs the compiled loop in chunks of ``chunk`` steps and checks the state between
    chunks (:meth:`RingModel.check`), so a ring that collapses is stopped early. With
    friction the tangential springs count from ``history`` (the last converged state's;
    default: none, a ring just assembled at ``x``) and the result carries the history at
    the new state and the work dissipated.

    Raises
    ------
    ConvergenceError
        if the tolerance is not reached within ``max_steps`` steps.
    RingCollapseError
        if walls pass through walls or disks leave their cells.
    """
    tol = positive_length("force_tolerance_n", force_tolerance_n, ParameterError)
    history = model.friction_history(x, history)
    if fire is not None:
        return _minimise(model, x, load, tol, max_steps, fire, chunk, where, history)
    fire = fire_params(model)
    try:
        return _minimise(model, x, load, tol, max_steps, fire, chunk, where, history)
    except ConvergenceError as exc:
        if fire == SAFE_FIRE:
            raise
        # many contacts on one node can make the curvature exceed the bound's estimate
        # of it: the steps of 1.8/sqrt(bound) then oscillate; start again with the safe
        # step of the hinged-bar model
        log.info("%s: %s; again with FIRE's safe step", where or "relaxation", exc)
        return _minimise(model, x, load, tol, max_steps, SAFE_FIRE, chunk, where, history)


def _minimise(model: RingModel, x, load: KernelLoad, tol: float, max_steps: int,
              fire: FireParams, chunk: int, where: str,
              history: FrictionState | None) -> Relaxation:
    """The chunked FIRE run of :func:`relax` with the given parameters."""
    x = np.ascontiguousarray(x, dtype=float).reshape(-1, 2).copy()
    v = np.zeros_like(x)
    f = np.zeros_like(x)
    system = model.system(load, model.wall_contacts(x), history)
    rate = model.stiffest_rate() if fire == SAFE_FIRE else curvature_rate(model, system, x)
    dt = fire.dt / math.sqrt(rate)
    scalars = fire.initial_scalars(dt)
    params = fire.kernel_params()
    done, rebuilds = 0, 0
    while True:
        energy, n, status, fmax, scalars = kern.ring_fire(
            system, x, v, f, scalars, params, tol, min(chunk, max_steps - done))
        done += int(n)
        if system.parts[kern.REBUILD]:
            # a wall node or disk moved half the skin: list the contacts again, go on
            rebuilds += 1
            system = system._replace(**_listed(model.wall_contacts(x)))
            model.check(x, where=where)
            continue
        model.check(x, where=where)
        if status == 0:
            break
        if status == 2 or done >= max_steps:
            reason = "stuck (too many uphill steps)" if status == 2 else "step limit"
            raise ConvergenceError(
                f"{where or 'relaxation'}: FIRE did not converge ({reason} after {done} "
                f"steps, largest force {fmax:.3g} N > tolerance {tol:g} N); raise max_steps "
                "or the tolerance")
    parts = system.parts[: kern.N_PARTS].copy()
    log.debug("%s: converged in %d FIRE steps (%d wall-contact lists), max force %.2g N",
              where, done, rebuilds + 1, fmax)
    if history is None:
        return Relaxation(x, float(energy), parts, done, float(fmax), rebuilds)
    after, lost = advance(model, x, history)
    return Relaxation(x, float(energy), parts, done, float(fmax), rebuilds, after, lost)


def _listed(contacts) -> dict:
    """The fields of a RingSystem that new contact lists replace."""
    return {"ww": contacts.pairs, "pw_live": contacts.disk_walls, "x_ref": contacts.reference,
            "parts": np.zeros(kern.PARTS_BUFFER)}
