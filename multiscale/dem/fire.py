r"""FIRE 2.0 energy minimisation (Bitzek et al. 2006; Guénolé et al. 2020).

The *Fast Inertial Relaxation Engine* runs damped molecular dynamics (unit
masses) whose velocity is mixed towards the force,
:math:`v \leftarrow (1-\alpha) v + \alpha |v| \hat F`, with a time step that
grows while the power :math:`P = F \cdot v` stays positive. FIRE 2.0
(Guénolé et al., Comput. Mater. Sci. 175, 109584, 2020, Algorithm 2) adds:
semi-implicit (symplectic) Euler integration, a half step back and a velocity
reset when :math:`P \le 0` (uphill), bounds ``dt_min <= dt <= dt_max``, and an
initial delay during which ``dt`` is not reduced.

The algorithm is written once, as compiled code:

- :func:`fire_update` advances positions and velocities by one step, given the
  forces; its scalars (time step, mixing, counters) travel in a
  :class:`FireScalars` record and its parameters in a :class:`FireKernelParams`
  record, the frozen :class:`FireParams` as numba reads it;
- :func:`fire_loop` is the loop (forces, convergence test on the largest force,
  step) over any system: a typed record of fixed arrays and a compiled function
  ``forces(x, f, *system) -> energy``. It is inlined into one small cached driver
  per system (:func:`multiscale.dem.relax.relax_kernel` for disks among walls,
  used by the jamming too; :func:`multiscale.ring._kernels.ring_fire` for the
  ring), so each driver is compiled once and read from numba's cache afterwards.

:func:`minimize` is the readable driver for a Python ``energy_and_force``
callable, an ``init``/``step`` pair over an explicit :class:`FireState`; the
compiled drivers are tested against it.

Bitzek, Koskinen, Gähler, Moseler, Gumbsch, Phys. Rev. Lett. 97, 170201 (2006).
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import NamedTuple

import numpy as np
from numba import njit, types
from numba.extending import intrinsic

from multiscale._validate import finite_number, integer_at_least
from multiscale.errors import ParameterError

__all__ = [
    "CONVERGED",
    "MAX_STEPS",
    "STATUS_NAMES",
    "STUCK",
    "FireKernelParams",
    "FireParams",
    "FireRun",
    "FireScalars",
    "FireState",
    "MinimizeResult",
    "fire_init",
    "fire_loop",
    "fire_start",
    "fire_step",
    "fire_update",
    "max_force",
    "minimize",
]

log = logging.getLogger(__name__)

#: Outcomes of :func:`fire_loop`, indices into :data:`STATUS_NAMES`.
CONVERGED, MAX_STEPS, STUCK = 0, 1, 2
STATUS_NAMES = ("converged", "max_steps", "stuck")


class FireKernelParams(NamedTuple):
    """The parameters of :class:`FireParams` as the compiled kernels read them.

    Built once by :meth:`FireParams.kernel_params`; the same fields, ``dt`` in
    the caller's time unit.
    """

    dt: float
    dt_max_factor: float
    dt_min_factor: float
    n_delay: int
    f_inc: float
    f_dec: float
    alpha_start: float
    f_alpha: float
    max_uphill: int
    initial_delay: bool


class FireScalars(NamedTuple):
    """The scalar part of a FIRE 2.0 state (positions, velocities and forces are arrays).

    Attributes
    ----------
    dt, alpha : float
        Time step and velocity mixing.
    dt_max, dt_min : float
        Bounds on ``dt`` for this run: the factors of :class:`FireParams` times
        the initial step.
    n_positive, n_negative : int
        Steps in a row with ``P > 0`` and with ``P <= 0``.
    n_steps : int
        Steps taken since the start (the initial delay counts them).
    """

    dt: float
    alpha: float
    dt_max: float
    dt_min: float
    n_positive: int
    n_negative: int
    n_steps: int


class FireRun(NamedTuple):
    """Outcome of :func:`fire_loop`: the energy and largest force at the last
    positions, the steps taken in this call, the status (:data:`CONVERGED`,
    :data:`MAX_STEPS` or :data:`STUCK`) and the scalars to continue from."""

    energy: float
    n_steps: int
    status: int
    max_force: float
    scalars: FireScalars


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

    def kernel_params(self) -> FireKernelParams:
        """These parameters as the typed record that the compiled kernels read."""
        return FireKernelParams(float(self.dt), float(self.dt_max_factor),
                                float(self.dt_min_factor), int(self.n_delay), float(self.f_inc),
                                float(self.f_dec), float(self.alpha_start), float(self.f_alpha),
                                int(self.max_uphill), bool(self.initial_delay))

    def initial_scalars(self, dt: float | None = None) -> FireScalars:
        """The scalars of a run at rest whose initial step is ``dt`` (default ``self.dt``)."""
        return fire_start(self.kernel_params(), float(self.dt if dt is None else dt))


# -------------------------------------------------------------- compiled kernels
@njit(cache=True)
def fire_start(params, dt):
    """The :class:`FireScalars` of a run at rest with initial step ``dt``.

    ``params`` is a :class:`FireKernelParams`; the bounds on the step are its
    factors times ``dt``.
    """
    return FireScalars(dt, params.alpha_start, params.dt_max_factor * dt,
                       params.dt_min_factor * dt, 0, 0, 0)


@njit(cache=True)
def fire_update(x, v, f, scalars, params):
    """Advance ``x`` and ``v`` in place by one FIRE 2.0 step, given the forces ``f`` at ``x``.

    Parameters
    ----------
    x, v, f : C-contiguous float arrays of one shape
        Positions and velocities are updated in place.
    scalars : FireScalars
    params : FireKernelParams

    Returns
    -------
    (FireScalars, bool)
        The new scalars, and False when more than ``max_uphill`` uphill steps came
        in a row (stop; ``x`` and ``v`` are then unchanged).
    """
    xs, vs, fs = x.reshape(-1), v.reshape(-1), f.reshape(-1)
    dt, alpha = scalars.dt, scalars.alpha
    n_positive, n_negative = scalars.n_positive, scalars.n_negative
    power = 0.0
    for i in range(fs.size):
        power += fs[i] * vs[i]
    if power > 0.0:
        n_positive += 1
        n_negative = 0
        if n_positive > params.n_delay:
            dt = min(dt * params.f_inc, scalars.dt_max)
            alpha *= params.f_alpha
    else:
        n_positive = 0
        n_negative += 1
        if n_negative > params.max_uphill:
            return FireScalars(dt, alpha, scalars.dt_max, scalars.dt_min, n_positive,
                               n_negative, scalars.n_steps), False
        # half step back along the step just taken, then stop
        for i in range(xs.size):
            xs[i] -= 0.5 * dt * vs[i]
            vs[i] = 0.0
        if not (params.initial_delay and scalars.n_steps < params.n_delay):
            if dt * params.f_dec >= scalars.dt_min:
                dt *= params.f_dec
            alpha = params.alpha_start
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
    return FireScalars(dt, alpha, scalars.dt_max, scalars.dt_min, n_positive, n_negative,
                       scalars.n_steps + 1), True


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


@intrinsic
def _call_forces(typingctx, forces, x, f, system):
    """``forces(x, f, *system)`` in compiled code, the system's fields passed as borrowed.

    Taking an array out of a tuple costs numba a reference-count increment and
    decrement (atomic, ~5 % of a FIRE step of seven disks); spreading the record
    into the call in LLVM costs nothing, as if the fields were the caller's own
    arguments.
    """
    if not isinstance(system, types.BaseTuple):
        return None
    sig = typingctx.resolve_function_type(forces, (x, f) + tuple(system.types), {})
    if sig is None:
        return None

    def codegen(context, builder, signature, args):
        fields = [builder.extract_value(args[3], i) for i in range(len(system.types))]
        return context.get_function(forces, sig)(builder, [args[1], args[2]] + fields)

    return sig.return_type(forces, x, f, system), codegen


@njit(inline="always")
def fire_loop(forces, system, x, v, f, scalars, params, force_tolerance, max_steps):
    """FIRE 2.0 on ``x`` in place until the largest force is below ``force_tolerance``.

    Parameters
    ----------
    forces : compiled function
        ``forces(x, f, *system) -> energy``: the energy at ``x``; the forces
        (minus its gradient) added to ``f``, which the loop zeroes first.
    system : typed record (a NamedTuple)
        The fixed arrays and constants that ``forces`` reads, in its order.
    x, v, f : C-contiguous float arrays of one shape
        Positions and velocities (updated in place) and the forces' buffer
        (the forces at the final ``x`` on return).
    scalars : FireScalars
        Where to start (:func:`fire_start`, or the scalars of the previous call:
        a driver can run in chunks).
    params : FireKernelParams
    force_tolerance : float
        Convergence when the largest row norm of ``f`` is below it.
    max_steps : int
        Steps allowed in this call.

    Returns
    -------
    FireRun

    Notes
    -----
    Inlined (numba IR) into one cached driver per system, e.g.::

        @njit(cache=True)
        def relax_kernel(system, x, v, f, scalars, params, force_tolerance, max_steps):
            return fire_loop(accumulate, system, x, v, f, scalars, params,
                             force_tolerance, max_steps)

    A compiled function passed at run time cannot be cached by numba; inlined, it
    is an ordinary call of the driver's module. numba checks a cached driver
    against its own source file only: after editing this loop or
    :func:`fire_update`, delete the drivers' ``__pycache__`` entries.
    """
    f[:] = 0.0
    energy = _call_forces(forces, x, f, system)
    status = MAX_STEPS
    done = 0
    while True:
        fmax = max_force(f)
        if fmax < force_tolerance:
            status = CONVERGED
            break
        if done >= max_steps:
            break
        scalars, ok = fire_update(x, v, f, scalars, params)
        if not ok:
            status = STUCK
            break
        done += 1
        f[:] = 0.0
        energy = _call_forces(forces, x, f, system)
    return FireRun(energy, done, status, fmax, scalars)


# ------------------------------------------------------ the reference Python driver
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
    # dt bounds are relative to the initial step, params.dt
    start = params.initial_scalars()
    scalars = start._replace(dt=float(state.dt), alpha=float(state.alpha),
                             n_positive=state.n_positive, n_negative=state.n_negative,
                             n_steps=state.n_steps)
    scalars, ok = fire_update(x, v, f, scalars, params.kernel_params())
    if not ok:
        return replace(state, stuck=True)
    u, f_new = energy_and_force(x)
    return FireState(x, v, _as_rows(f_new).reshape(x.shape), float(u), scalars.dt,
                     scalars.alpha, scalars.n_positive, scalars.n_negative, scalars.n_steps)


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
