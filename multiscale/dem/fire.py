r"""FIRE 2.0 energy minimisation (Bitzek et al. 2006; Guénolé et al. 2020).

The *Fast Inertial Relaxation Engine* runs damped molecular dynamics (unit
masses) whose velocity is mixed towards the force,
:math:`v \leftarrow (1-\alpha) v + \alpha |v| \hat F`, with a time step that
grows while the power :math:`P = F \cdot v` stays positive. FIRE 2.0
(Guénolé et al., Comput. Mater. Sci. 175, 109584, 2020, Algorithm 2) adds:
semi-implicit (symplectic) Euler integration, a half step back and a velocity
reset when :math:`P \le 0` (uphill), bounds ``dt_min <= dt <= dt_max``, and an
initial delay during which ``dt`` is not reduced.

The algorithm is an ``init``/``step`` pair over an explicit :class:`FireState`;
:func:`minimize` is the driver that owns the convergence test. The update
itself, :func:`fire_update`, is one compiled kernel that the compiled drivers
of the package (e.g. :func:`multiscale.dem.relax.relax_disks`) share.

Bitzek, Koskinen, Gähler, Moseler, Gumbsch, Phys. Rev. Lett. 97, 170201 (2006).
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np
from numba import njit

from multiscale._validate import finite_number, integer_at_least
from multiscale.errors import ParameterError

__all__ = [
    "FireParams",
    "FireState",
    "MinimizeResult",
    "fire_init",
    "fire_step",
    "fire_update",
    "max_force",
    "minimize",
]

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class FireParams:
    """Parameters of FIRE 2.0 (defaults from Guénolé et al. 2020, Table 1).

    ``dt`` is the initial time step in the units of the caller (compiled disk
    drivers measure it in units of the fastest contact's inverse angular
    frequency); ``dt_max = dt_max_factor * dt``, ``dt_min = dt_min_factor * dt``.
    """

    dt: float = 0.1
    dt_max_factor: float = 10.0
    dt_min_factor: float = 0.02
    n_delay: int = 20
    f_inc: float = 1.1
    f_dec: float = 0.5
    alpha_start: float = 0.25
    f_alpha: float = 0.99
    max_uphill: int = 2000
    initial_delay: bool = True

    def __post_init__(self):
        def positive(name):
            value = finite_number(name, getattr(self, name))
            if value <= 0.0:
                raise ParameterError(f"FIRE {name} must be > 0, got {value!r}")
            return value

        for name in ("dt", "dt_max_factor", "dt_min_factor", "f_inc", "f_dec", "alpha_start",
                     "f_alpha"):
            positive(name)
        if not self.dt_min_factor <= 1.0 <= self.dt_max_factor:
            raise ParameterError(
                f"FIRE needs dt_min_factor <= 1 <= dt_max_factor, got {self.dt_min_factor!r} "
                f"and {self.dt_max_factor!r}"
            )
        if self.f_inc <= 1.0 or self.f_dec >= 1.0 or self.f_alpha >= 1.0 or self.alpha_start >= 1:
            raise ParameterError(
                "FIRE needs f_inc > 1, f_dec < 1, f_alpha < 1 and alpha_start < 1; got "
                f"f_inc={self.f_inc}, f_dec={self.f_dec}, f_alpha={self.f_alpha}, "
                f"alpha_start={self.alpha_start}"
            )
        integer_at_least("n_delay", self.n_delay, 0)
        integer_at_least("max_uphill", self.max_uphill, 1)

    def kernel_array(self, dt: float | None = None) -> np.ndarray:
        """The parameters as the float array that :func:`fire_update` reads.

        ``[dt_max, dt_min, n_delay, f_inc, f_dec, alpha_start, f_alpha, max_uphill,
        initial_delay]`` for the initial step ``dt`` (default ``self.dt``).
        """
        dt = self.dt if dt is None else dt
        return np.array([
            self.dt_max_factor * dt, self.dt_min_factor * dt, self.n_delay, self.f_inc,
            self.f_dec, self.alpha_start, self.f_alpha, self.max_uphill,
            1.0 if self.initial_delay else 0.0,
        ])


@njit(cache=True)
def fire_update(x, v, f, scalars, counters, params):
    """Advance ``x`` and ``v`` by one FIRE 2.0 step, given the forces ``f`` at ``x``.

    Parameters
    ----------
    x, v, f : C-contiguous float arrays of one shape
        Positions and velocities are updated in place.
    scalars : (2,) float array
        ``[dt, alpha]``, updated in place.
    counters : (3,) int array
        ``[steps with P > 0 in a row, steps with P <= 0 in a row, step]``, updated.
    params : (9,) float array
        From :meth:`FireParams.kernel_array`.

    Returns
    -------
    bool
        False when more than ``max_uphill`` uphill steps came in a row (stop).
    """
    xs, vs, fs = x.reshape(-1), v.reshape(-1), f.reshape(-1)
    dt, alpha = scalars[0], scalars[1]
    power = 0.0
    for i in range(fs.size):
        power += fs[i] * vs[i]
    if power > 0.0:
        counters[0] += 1
        counters[1] = 0
        if counters[0] > params[2]:
            dt = min(dt * params[3], params[0])
            alpha *= params[6]
    else:
        counters[0] = 0
        counters[1] += 1
        if counters[1] > params[7]:
            return False
        # half step back along the step just taken, then stop
        for i in range(xs.size):
            xs[i] -= 0.5 * dt * vs[i]
            vs[i] = 0.0
        if not (params[8] > 0.0 and counters[2] < params[2]):
            if dt * params[4] >= params[1]:
                dt *= params[4]
            alpha = params[5]
    # semi-implicit Euler with velocity mixing
    vv = 0.0
    ff = 0.0
    for i in range(vs.size):
        vs[i] += dt * fs[i]
        vv += vs[i] * vs[i]
        ff += fs[i] * fs[i]
    if ff > 0.0:
        mix = alpha * np.sqrt(vv / ff)
        for i in range(vs.size):
            vs[i] = (1.0 - alpha) * vs[i] + mix * fs[i]
    for i in range(xs.size):
        xs[i] += dt * vs[i]
    counters[2] += 1
    scalars[0] = dt
    scalars[1] = alpha
    return True


@njit(cache=True)
def max_force(f):
    """Largest norm of a row of ``f`` (the force on one particle); (n, d) -> float."""
    best = 0.0
    for i in range(f.shape[0]):
        s = 0.0
        for k in range(f.shape[1]):
            s += f[i, k] * f[i, k]
        if s > best:
            best = s
    return np.sqrt(best)


@dataclass(frozen=True, eq=False)
class FireState:
    """State of a FIRE minimisation (arrays are owned by the state)."""

    positions: np.ndarray
    velocities: np.ndarray
    forces: np.ndarray
    energy: float
    dt: float
    alpha: float
    n_positive: int = 0
    n_negative: int = 0
    n_steps: int = 0
    stuck: bool = False

    @property
    def kinetic_energy(self) -> float:
        return 0.5 * float(np.sum(self.velocities**2))

    @property
    def max_force(self) -> float:
        return float(max_force(self.forces.reshape(len(self.forces), -1)))


EnergyForce = Callable[[np.ndarray], tuple[float, np.ndarray]]


def _as_rows(x: np.ndarray) -> np.ndarray:
    x = np.array(x, dtype=float)
    return x.reshape(-1, 1) if x.ndim == 1 else x


def fire_init(positions: np.ndarray, energy_and_force: EnergyForce,
              params: FireParams = FireParams()) -> FireState:
    """The state at rest at ``positions``; ``energy_and_force(x) -> (U, -dU/dx)``."""
    x = _as_rows(positions)
    u, f = energy_and_force(x)
    return FireState(x, np.zeros_like(x), _as_rows(f).reshape(x.shape), float(u),
                     params.dt, params.alpha_start)


def fire_step(state: FireState, energy_and_force: EnergyForce,
              params: FireParams = FireParams()) -> FireState:
    """One FIRE 2.0 step: a new state (the old one is unchanged)."""
    x = np.ascontiguousarray(state.positions).copy()
    v = np.ascontiguousarray(state.velocities).copy()
    f = np.ascontiguousarray(state.forces)
    scalars = np.array([state.dt, state.alpha])
    counters = np.array([state.n_positive, state.n_negative, state.n_steps], dtype=np.int64)
    # dt bounds are relative to the initial step, params.dt
    ok = fire_update(x, v, f, scalars, counters, params.kernel_array())
    if not ok:
        return replace(state, stuck=True)
    u, f_new = energy_and_force(x)
    return FireState(x, v, _as_rows(f_new).reshape(x.shape), float(u), float(scalars[0]),
                     float(scalars[1]), int(counters[0]), int(counters[1]), int(counters[2]))


@dataclass(frozen=True, eq=False)
class MinimizeResult:
    """Outcome of a minimisation.

    Attributes
    ----------
    positions : array
    energy : float
    forces : array
    converged : bool
        True only if the largest force fell below the tolerance.
    n_steps : int
    max_force : float
    reason : str
        ``"converged"``, ``"max_steps"`` or ``"stuck"`` (too many uphill steps in a row).
    """

    positions: np.ndarray
    energy: float
    forces: np.ndarray
    converged: bool
    n_steps: int
    max_force: float
    reason: str


def minimize(energy_and_force: EnergyForce, positions: np.ndarray,
             params: FireParams = FireParams(), force_tolerance: float = 1e-10,
             max_steps: int = 100_000,
             callback: Callable[[FireState], None] | None = None) -> MinimizeResult:
    """Minimise with FIRE 2.0 until the largest force is below ``force_tolerance``.

    Parameters
    ----------
    energy_and_force : callable
        ``x -> (U, F)`` with ``F = -dU/dx`` of the shape of ``x``.
    positions : (n, d) array
        Start; each row is a particle, whose force norm enters the test.
    params : FireParams
    force_tolerance : float
        Convergence when ``max_i |F_i| < force_tolerance``.
    max_steps : int
    callback : callable, optional
        Called with every state, the initial one included.
    """
    tol = finite_number("force_tolerance", force_tolerance)
    if tol <= 0.0:
        raise ParameterError(f"force_tolerance must be > 0, got {tol!r}")
    max_steps = integer_at_least("max_steps", max_steps, 0)
    state = fire_init(positions, energy_and_force, params)
    if callback is not None:
        callback(state)
    reason = "max_steps"
    while True:
        if state.max_force < tol:
            reason = "converged"
            break
        if state.n_steps >= max_steps:
            break
        state = fire_step(state, energy_and_force, params)
        if state.stuck:
            reason = "stuck"
            break
        if callback is not None:
            callback(state)
    log.debug("FIRE %s after %d steps, max force %.3g", reason, state.n_steps, state.max_force)
    return MinimizeResult(state.positions, state.energy, state.forces, reason == "converged",
                          state.n_steps, state.max_force, reason)
