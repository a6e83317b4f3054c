"""The fit: joint spacing and offset whose densest packings have the paper's phi.

The radii follow from the single-disk packing fractions (exactly, for every point:
:func:`~multiscale.geometry.shape.sized`), so the search runs over the two shape
parameters the densest packings depend on, against the two densest packing
fractions: a square problem. It is derivative-free (the densest phi is piecewise
smooth: each configuration's phi is smooth in the shape while it exists, and the
densest one changes across the shape space):

1. a grid over the bounds, for both branches of sized cells (wide and deep), all
   points at once on the executor (it also maps how the objective varies);
2. Nelder-Mead (scipy) from the best printable grid point, on its branch, in
   coordinates scaled
   by the grid spacing, an infeasible point scoring :data:`INFEASIBLE`;
3. central differences at the optimum: the Jacobian d phi / d (spacing, offset),
   whose inverse turns the paper's rounding of phi (+-0.0005) into the
   uncertainty of the parameters (how flat the objective is).

Every evaluation is cached (:mod:`.evaluate`) and the history is written to
``OUT/evaluations.json`` as the fit goes; the same command resumes, and a finished
fit reruns from the cache in seconds.
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.optimize import minimize

from multiscale._validate import finite_number, integer_at_least
from multiscale.errors import ParameterError
from multiscale.fit.evaluate import Evaluation, EvaluationSettings, evaluate_points
from multiscale.fit.targets import PaperTargets
from multiscale.geometry.shape import BRANCHES
from multiscale.io.json import write_json_atomic

__all__ = ["FitResult", "FitSettings", "fit_cell"]

log = logging.getLogger(__name__)

#: Objective of a shape that cannot be built or printed (phi residuals are < 1).
INFEASIBLE = 10.0
#: Rounding of the paper's packing fractions (3 digits): the data's own resolution.
PHI_ROUNDING = 0.0005


@dataclass(frozen=True)
class FitSettings:
    """The search: bounds, grid and optimiser's limits.

    Attributes
    ----------
    spacing_bounds : (float, float)
        Range of the joint spacing (share of the cell's angle of the middle element).
    offset_bounds : (float, float)
        Range of the joint offset, mm.
    grid : (int, int)
        Grid points along spacing and offset.
    max_refinements : int
        Evaluations Nelder-Mead may spend.
    xatol : float
        Nelder-Mead's tolerance on the parameters, in grid spacings.
    fatol : float
        Nelder-Mead's tolerance on the objective (sum of squared phi residuals).
    derivative_step : float
        Step of the central differences, in grid spacings.
    """

    spacing_bounds: tuple[float, float] = (0.25, 0.55)
    offset_bounds: tuple[float, float] = (-2.0, 34.0)
    grid: tuple[int, int] = (4, 6)
    max_refinements: int = 24
    xatol: float = 0.02
    fatol: float = 1e-8
    derivative_step: float = 0.125
    branches: tuple[str, ...] = BRANCHES

    def __post_init__(self):
        for name in ("spacing_bounds", "offset_bounds"):
            lo, hi = (finite_number(name, v) for v in getattr(self, name))
            if not lo < hi:
                raise ParameterError(f"{name} must be (low, high) with low < high, got "
                                     f"{getattr(self, name)!r}")
            object.__setattr__(self, name, (lo, hi))
        if not (0.0 < self.spacing_bounds[0] and self.spacing_bounds[1] < 1.0):
            raise ParameterError(f"spacing_bounds must lie in (0, 1), got "
                                 f"{self.spacing_bounds!r}")
        object.__setattr__(self, "grid", tuple(integer_at_least("grid", g, 2)
                                               for g in self.grid))
        integer_at_least("max_refinements", self.max_refinements, 0)
        object.__setattr__(self, "branches", tuple(self.branches))
        bad = sorted(set(self.branches) - set(BRANCHES))
        if bad or not self.branches:
            raise ParameterError(f"branches must be among {', '.join(BRANCHES)}, got "
                                 f"{list(self.branches)!r}")

    @property
    def steps(self) -> np.ndarray:
        """Grid spacing along (spacing, offset)."""
        return np.array([(b[1] - b[0]) / (g - 1) for b, g in
                         zip((self.spacing_bounds, self.offset_bounds), self.grid, strict=True)])

    def grid_points(self) -> list[tuple[float, float, str]]:
        s = np.linspace(*self.spacing_bounds, self.grid[0])
        o = np.linspace(*self.offset_bounds, self.grid[1])
        return [(float(a), float(b), branch) for branch in self.branches for a in s for b in o]

    def to_dict(self) -> dict:
        return {"spacing_bounds": list(self.spacing_bounds),
                "offset_bounds_mm": list(self.offset_bounds), "grid": list(self.grid),
                "max_refinements": self.max_refinements, "xatol_grid_steps": self.xatol,
                "fatol": self.fatol, "derivative_step_grid_steps": self.derivative_step,
                "branches": list(self.branches)}


@dataclass(frozen=True)
class FitResult:
    """The fitted shape and how well it is determined.

    Attributes
    ----------
    best : Evaluation
        The best printable point evaluated.
    history : list of Evaluation
        Every evaluation, in the order made (grid, refinement, derivatives).
    jacobian : (n_targets, 2) array or None
        d phi_densest / d (joint spacing, joint offset in mm) at ``best``.
    std : (2,) array or None
        Parameter uncertainty from :data:`PHI_ROUNDING` through the Jacobian.
    """

    best: Evaluation
    history: list[Evaluation]
    targets: PaperTargets
    settings: FitSettings
    evaluation: EvaluationSettings
    jacobian: np.ndarray | None
    std: np.ndarray | None
    seconds: float
    counts: dict = field(default_factory=dict)

    @property
    def rms_residual(self) -> float:
        return math.sqrt(self.best.objective / len(self.best.residuals))

    def to_dict(self) -> dict:
        feasible = [e for e in self.history if e.feasible]
        reach = {str(n): max(e.densest[i].best for e in feasible)
                 for i, n in enumerate(self.targets.particles)}
        per_branch = {}
        for branch in self.settings.branches:
            mine = [e for e in feasible if e.branch == branch]
            if mine:
                per_branch[branch] = min(mine, key=lambda e: e.objective).to_dict()
        return {
            "targets": self.targets.to_dict(),
            "fit": self.settings.to_dict(),
            "evaluation": self.evaluation.to_dict(),
            "detectable_fraction_99": self.evaluation.detectable_fraction(0.99),
            "best": self.best.to_dict(packings=True),
            "rms_residual": self.rms_residual,
            "jacobian": None if self.jacobian is None else self.jacobian.tolist(),
            "std_from_phi_rounding": None if self.std is None else self.std.tolist(),
            "phi_rounding": PHI_ROUNDING,
            "largest_densest_phi_seen": reach,
            "best_per_branch": per_branch,
            "evaluations": self.counts,
            "seconds": self.seconds,
        }


def _jacobian(center: Evaluation, plus_minus: list[Evaluation], steps: np.ndarray):
    """Central differences d phi_N / d p from the four points around ``center``."""
    if not all(e.feasible for e in plus_minus):
        return None, None
    cols = []
    for k in range(2):
        hi, lo = plus_minus[2 * k], plus_minus[2 * k + 1]
        cols.append([(a.best - b.best) / (2.0 * steps[k])
                     for a, b in zip(hi.densest, lo.densest, strict=True)])
    jac = np.array(cols).T
    gram = jac.T @ jac
    if np.linalg.cond(gram) > 1e12:
        return jac, np.array([math.inf, math.inf])
    return jac, PHI_ROUNDING * np.sqrt(np.diag(np.linalg.inv(gram)))


def fit_cell(targets: PaperTargets, settings: FitSettings, evaluation: EvaluationSettings,
             out: str | Path, executor, on_chunk: Callable[[int], None] | None = None,
             cache: str | Path | None = None) -> FitResult:
    """Fit the joint spacing and offset; writes ``OUT/evaluations.json`` and ``OUT/fit.json``.

    Parameters
    ----------
    targets, settings, evaluation
        What to fit, how to search, how to measure one shape.
    out : path
        Directory of the results (and of the cache, ``OUT/cache``, unless ``cache``).
    executor
        From :func:`multiscale.parallel.make_executor`; the result does not depend on it.
    on_chunk : callable, optional
        Called with the trials of each chunk computed (progress).

    Raises
    ------
    ParameterError
        if no grid point is printable (the message gives the first point's reason).
    """
    t0 = time.perf_counter()
    out = Path(out)
    cache = out / "cache" if cache is None else Path(cache)
    history: list[Evaluation] = []
    counts = {"grid": 0, "refinement": 0, "derivatives": 0}

    def run(points, phase):
        found = evaluate_points(points, targets, evaluation, cache, executor, on_chunk)
        history.extend(found)
        counts[phase] += len(found)
        write_json_atomic(out / "evaluations.json", [e.to_dict() for e in history])
        return found

    grid = run(settings.grid_points(), "grid")
    feasible = [e for e in grid if e.feasible]
    if not feasible:
        raise ParameterError(f"no point of the grid is a printable cell (e.g. spacing "
                             f"{grid[0].joint_spacing:g}, offset {grid[0].joint_offset:g} mm: "
                             f"{grid[0].reason}); widen --spacing-bounds / --offset-bounds")
    start = min(feasible, key=lambda e: e.objective)
    steps = settings.steps
    lower = np.array([settings.spacing_bounds[0], settings.offset_bounds[0]])
    upper = np.array([settings.spacing_bounds[1], settings.offset_bounds[1]])

    def objective(z):
        point = lower + np.asarray(z) * steps
        (e,) = run([(float(point[0]), float(point[1]), start.branch)], "refinement")
        return e.objective if e.feasible else INFEASIBLE

    if settings.max_refinements > 0:
        z0 = (np.array([start.joint_spacing, start.joint_offset]) - lower) / steps
        simplex = np.array([z0, z0 + [0.5, 0.0], z0 + [0.0, 0.5]])
        simplex = np.clip(simplex, 0.0, (upper - lower) / steps)
        minimize(objective, z0, method="Nelder-Mead",
                 bounds=list(zip(np.zeros(2), (upper - lower) / steps, strict=True)),
                 options={"initial_simplex": simplex, "xatol": settings.xatol,
                          "fatol": settings.fatol, "maxfev": settings.max_refinements})
    best = min((e for e in history if e.feasible), key=lambda e: e.objective)
    h = settings.derivative_step * steps
    around = [(best.joint_spacing + h[0], best.joint_offset, best.branch),
              (best.joint_spacing - h[0], best.joint_offset, best.branch),
              (best.joint_spacing, best.joint_offset + h[1], best.branch),
              (best.joint_spacing, best.joint_offset - h[1], best.branch)]
    jac, std = _jacobian(best, run(around, "derivatives"), h)
    result = FitResult(best, history, targets, settings, evaluation, jac, std,
                       time.perf_counter() - t0, dict(counts))
    write_json_atomic(out / "fit.json", result.to_dict())
    log.info("fit: %d evaluations, best objective %.3g in %.1f s", len(history),
             best.objective, result.seconds)
    return result
