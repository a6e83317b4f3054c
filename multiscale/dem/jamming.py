"""The paper's jamming protocol for disks in a cell with fixed walls.

Pashine et al. (2023), Methods: random centres in the free region at
``phi < 1e-3``; grow the radii by ``dphi/phi = 2e-3`` and minimise (FIRE); while
the pressure ``P < P_t`` keep growing; when ``P > P_t`` return to the state
before the last growth and grow by half the step; stop when
``|P - P_t| / P_t < 1e-4``. ``P_t = 1e-7`` in units of ``eps / sigma^2``
(``sigma`` the mean disk diameter). The jammed geometry does not depend on
``eps`` or on the absolute size, so the minimisations run with ``eps = 1``.

Exact shortcuts (the packings are the ones the plain protocol returns):

- while nothing overlaps, the growth steps are no-ops; the radii jump to the
  last point of the same ``phi`` grid before the first contact;
- each minimisation is FIRE to a loose force tolerance, then Newton's method on
  the settled contact network to the tight one (FIRE alone creeps there: the
  landscape near jamming is soft). Newton hands back to FIRE when a contact
  breaks or forms or the curvature is negative.

Every trial's work is bounded; a trial that ends without a valid jammed packing
gets its reason (``no_convergence``, ``pressure_jump``: P jumped across P_t as
the packing rearranged inside a step, ``max_growth_steps``, ``unstable``: the
Hessian has a negative eigenvalue) and is never kept as jammed.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field

import numpy as np

from multiscale._validate import finite_number, integer_at_least
from multiscale.dem import _jamming_kernel as kernel
from multiscale.dem.contacts import Potential, Walls, all_pairs, contacts, disk_wall_pairs
from multiscale.dem.fire import FireParams
from multiscale.dem.newton import hessian
from multiscale.dem.packing import Packing
from multiscale.errors import GeometryError, ParameterError
from multiscale.geometry import Cell

__all__ = ["JammingParams", "JammingResult", "find_rattlers", "jam", "trial_seed"]

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class JammingParams:
    """Parameters of the protocol (defaults: the paper's) and of its numerics.

    Attributes
    ----------
    target_pressure : float
        P_t in eps / sigma^2.
    pressure_tolerance : float
        Relative: stop when ``|P - P_t| / P_t`` is below it.
    growth_step : float
        ``dphi / phi`` of a growth step.
    initial_phi : float
        Packing fraction of the random start (< 1e-3).
    force_tolerance : float
        Largest force on a disk at convergence, eps / sigma. At ``P_t`` the mean
        contact force is ~1e-7 eps/sigma, so 1e-13 pins P far below 1e-4.
    newton_start_tolerance : float
        FIRE's tolerance before Newton takes over (eps / sigma).
    use_newton : bool
        False gives the plain protocol (FIRE only).
    min_step : float
        Smallest ``dphi / phi`` before the trial is declared a pressure jump.
    max_relax_steps, max_growth_steps, max_fire_steps : int
        Bounds on the work of one relaxation, of growth steps, and of all FIRE
        steps of a trial.
    stability_tolerance : float
        A Hessian eigenvalue below ``-stability_tolerance * lambda_max`` is unstable.
    fire : FireParams
        FIRE's parameters (``dt`` in units of the stiffest contact's 1/omega).
    """

    target_pressure: float = 1e-7
    pressure_tolerance: float = 1e-4
    growth_step: float = 2e-3
    initial_phi: float = 1e-4
    force_tolerance: float = 1e-13
    newton_start_tolerance: float = 1e-10
    use_newton: bool = True
    min_step: float = 1e-15
    max_relax_steps: int = 1_000_000
    max_growth_steps: int = 100_000
    max_fire_steps: int = 5_000_000
    stability_tolerance: float = 1e-9
    alpha: float = 2.0
    fire: FireParams = field(default_factory=FireParams)

    def __post_init__(self):
        for name in ("target_pressure", "pressure_tolerance", "growth_step", "initial_phi",
                     "force_tolerance", "newton_start_tolerance", "min_step",
                     "stability_tolerance"):
            value = finite_number(name, getattr(self, name))
            if value <= 0.0:
                raise ParameterError(f"{name} must be > 0, got {value!r}")
        if self.initial_phi >= 1e-3:
            raise ParameterError(f"initial_phi must be < 1e-3 (dilute start), got "
                                 f"{self.initial_phi!r}")
        for name in ("max_relax_steps", "max_growth_steps", "max_fire_steps"):
            integer_at_least(name, getattr(self, name), 1)
        if finite_number("alpha", self.alpha) <= 1.0:
            raise ParameterError(f"alpha must be > 1, got {self.alpha!r}")

    def kernel_params(self) -> kernel.JammingKernelParams:
        """These parameters as the typed record that the compiled protocol reads."""
        return kernel.JammingKernelParams(
            float(self.target_pressure), float(self.pressure_tolerance), float(self.growth_step),
            float(self.min_step), float(self.force_tolerance),
            float(self.newton_start_tolerance), bool(self.use_newton), float(self.alpha),
            int(self.max_relax_steps), int(self.max_growth_steps), int(self.max_fire_steps),
            self.fire.kernel_params())


@dataclass(frozen=True, eq=False)
class JammingResult:
    """Outcome of one jamming trial (lengths in mm, pressure in eps / sigma^2).

    ``valid`` is True only for a jammed, mechanically stable packing within the
    pressure tolerance; otherwise ``reason`` says why.
    """

    valid: bool
    reason: str
    positions_mm: np.ndarray
    radii_mm: np.ndarray
    phi: float
    pressure: float
    pp_contacts: np.ndarray
    pw_contacts: np.ndarray
    rattlers: np.ndarray
    min_eigenvalue: float
    growth_steps: int
    fire_steps: int
    newton_iterations: int
    seed: int | None
    cell_vertices_mm: np.ndarray
    wall_thickness_mm: float
    trial: int | None = None

    def to_packing(self, count: int = 1) -> Packing:
        """The packing as a :class:`Packing` record."""
        return Packing(self.positions_mm, self.radii_mm, self.phi, self.cell_vertices_mm,
                       self.wall_thickness_mm, self.pressure, self.pp_contacts,
                       self.pw_contacts, self.rattlers, count, self.trial)


def trial_seed(master_seed: int, trial: int) -> np.random.SeedSequence:
    """The seed of trial ``trial``: the same for any subset of trials or number of workers."""
    return np.random.SeedSequence(entropy=int(master_seed), spawn_key=(int(trial),))


def _radius_ratios(n_disks: int, radius_ratios) -> np.ndarray:
    n = integer_at_least("n_disks", n_disks, 1)
    if radius_ratios is None:
        return np.ones(n)
    ratios = np.asarray(radius_ratios, dtype=float).reshape(-1)
    if len(ratios) != n:
        raise ParameterError(f"radius_ratios has {len(ratios)} entries for {n} disks; give one "
                             "per disk")
    if not np.all(np.isfinite(ratios)) or np.any(ratios <= 0):
        raise ParameterError(f"radius_ratios must be finite and > 0, got {ratios.tolist()}")
    return ratios / ratios.mean()


def random_start(cell: Cell, ratios: np.ndarray, phi: float, rng: np.random.Generator):
    """Uniform random centres in the free region at packing fraction ``phi``.

    Returns ``(positions (n, 2), scale)`` with radii ``scale * ratios``, every disk
    inside the free region.
    """
    free = cell.free_region
    scale = math.sqrt(phi * free.area / (math.pi * float(np.sum(ratios**2))))
    lo, hi = free.vertices.min(axis=0), free.vertices.max(axis=0)
    pos = np.empty((len(ratios), 2))
    for i, r in enumerate(ratios * scale):
        for _ in range(100_000):
            p = rng.uniform(lo, hi)
            if free.contains(p[None, :], margin=r)[0]:
                pos[i] = p
                break
        else:  # pragma: no cover - a free region of positive area always accepts
            raise GeometryError("could not place a disk in the free region")
    return pos, scale


def find_rattlers(n_disks: int, pp_contacts: np.ndarray, pw_contacts: np.ndarray,
                  min_contacts: int = 3) -> np.ndarray:
    """Disks with fewer than ``min_contacts`` contacts, removed iteratively.

    A disk held by fewer than three contacts (2D, frictionless) carries no load
    at a stable minimum; removing it can leave a neighbour under-constrained too.
    """
    rattler = np.zeros(n_disks, dtype=bool)
    while True:
        z = np.zeros(n_disks, dtype=int)
        for j, k in pp_contacts:
            if not (rattler[j] or rattler[k]):
                z[j] += 1
                z[k] += 1
        for j, _ in pw_contacts:
            z[j] += 1
        new = (~rattler) & (z < min_contacts)
        if not new.any():
            return np.flatnonzero(rattler)
        rattler |= new


def jam(cell: Cell, n_disks: int, seed: int | np.random.SeedSequence = 0, radius_ratios=None,
        params: JammingParams | None = None, trial: int | None = None) -> JammingResult:
    """Jam ``n_disks`` disks in ``cell`` with the paper's protocol.

    Parameters
    ----------
    cell : Cell
        A convex cell with fixed walls (its wall thickness is respected).
    n_disks : int
    seed : int or SeedSequence
        Source of the random start.
    radius_ratios : (n,) array, optional
        Relative radii (polydisperse); equal disks by default.
    params : JammingParams, optional
    trial : int, optional
        Recorded in the result.
    """
    params = params or JammingParams()
    ratios = _radius_ratios(n_disks, radius_ratios)
    rng = np.random.default_rng(seed)
    start, scale0 = random_start(cell, ratios, params.initial_phi, rng)
    walls = Walls.of_cell(cell)
    pp = all_pairs(len(ratios))
    pw = disk_wall_pairs(len(ratios), len(walls.segments))
    pos = start.copy()
    work = np.zeros(4, dtype=np.int64)
    status, scale, pressure, growth = kernel.jam_trial(
        pos, ratios, walls.nodes, walls.segments, 0.5 * walls.thickness, pp, pw,
        cell.free_area, params.kernel_params(), scale0, work)
    radii = ratios * scale
    seed_value = seed if isinstance(seed, int) else None
    reason = kernel.STATUS_NAMES[status]
    pot = Potential(alpha=params.alpha)
    c = contacts(pos, radii, walls, pot, pp, pw)
    pp_c, pw_c = c.pp_pairs, c.pw_pairs
    rattlers = find_rattlers(len(ratios), pp_c, pw_c)
    min_eig = float("nan")
    # a disk outside its cell cannot be part of a packing, whatever its pressure says
    depth = cell.free_region.signed_distances(pos) - radii
    if status == kernel.JAMMED and np.any(depth < -1e-4 * radii):
        reason = "escaped"
    elif status == kernel.JAMMED:
        keep = np.setdiff1d(np.arange(len(ratios)), rattlers)
        if keep.size == 0:
            reason = "unstable"
        else:
            h = hessian(pos, radii, walls, pot, pp, pw)
            dofs = np.stack([2 * keep, 2 * keep + 1], axis=1).ravel()
            lam = np.linalg.eigvalsh(h[np.ix_(dofs, dofs)])
            min_eig = float(lam[0])
            if lam[0] < -params.stability_tolerance * abs(lam[-1]):
                reason = "unstable"
    valid = reason == "jammed"
    phi = float(math.pi * np.sum(radii**2) / cell.free_area)
    log.debug("trial %s: %s phi=%.6f P=%.4g growth=%d fire=%d newton=%d", trial, reason, phi,
              pressure, growth, work[0], work[1])
    return JammingResult(valid, reason, pos, radii, phi, float(pressure), pp_c, pw_c, rattlers,
                         min_eig, int(growth), int(work[0]), int(work[1]), seed_value,
                         np.array(cell.centerline.vertices), cell.wall_thickness, trial)
