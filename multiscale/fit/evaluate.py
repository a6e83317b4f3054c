"""One evaluation of the fit: the densest jammed packings of a cell shape.

A point is a joint spacing and offset and a branch (wide or deep cell);
:func:`~multiscale.geometry.shape.sized` gives the radii that meet the single-disk
packing fractions, and an enumeration of ``trials`` seeded trials per disk count
gives the densest packing fraction. The trials run as the enumeration's chunks
(:func:`multiscale.dem.enumerate.run_chunk`) on any executor, all chunks of all
points of a batch at once, and every chunk is written atomically to the cache as it
finishes, under a hash of its enumeration's spec: a rerun reads them back
(instant), a killed run loses at most the chunks in flight. Chunks are merged in
trial order, so the result does not depend on the number of workers.

How likely the densest packing is found: a configuration reached by a fraction p
of the random starts is missed by T independent trials with probability
``(1 - p)^T``; :meth:`EvaluationSettings.detectable_fraction` is the smallest p
found with probability ``confidence``.
"""

from __future__ import annotations

import hashlib
import json
import logging
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

from multiscale._validate import integer_at_least
from multiscale.dem.enumerate import EnumerationSpec, run_chunk
from multiscale.dem.jamming import JammingParams
from multiscale.dem.packing import Packing
from multiscale.dem.unique import UniquePackings
from multiscale.errors import ConfigError, GeometryError, ParameterError
from multiscale.fit.targets import PaperTargets
from multiscale.geometry.shape import CellShape, sized
from multiscale.geometry.symmetry import polygon_symmetries
from multiscale.io.json import write_json_atomic

__all__ = ["Densest", "Evaluation", "EvaluationSettings", "evaluate_points", "residuals_of"]

log = logging.getLogger(__name__)

#: Densest configurations kept per disk count in an evaluation's record.
KEPT = 5


@dataclass(frozen=True)
class EvaluationSettings:
    """How one shape is measured.

    Attributes
    ----------
    trials : int
        Jamming trials per disk count (trial i seeded from ``(seed, i)``).
    seed : int
        Master seed of every enumeration (the same for every point, so that nearby
        shapes see the same random starts).
    chunk_size : int
        Trials per cached chunk.
    wall_thickness : float
        Wall thickness, mm (held fixed by the fit).
    printable : bool
        Require every wall to hold its two flexure hinges as printed
        (:meth:`Ring.check_hinges_fit`); a shape that does not is infeasible.
    params : JammingParams
        The jamming protocol (the paper's by default).
    """

    trials: int = 1000
    seed: int = 0
    chunk_size: int = 100
    wall_thickness: float = 2.0
    printable: bool = True
    params: JammingParams = field(default_factory=JammingParams)

    def __post_init__(self):
        integer_at_least("trials", self.trials, 1)
        integer_at_least("seed", self.seed, 0)
        integer_at_least("chunk_size", self.chunk_size, 1)

    def detectable_fraction(self, confidence: float = 0.99) -> float:
        """The smallest share p of the trials a packing may hold and be found with
        probability ``confidence``: ``1 - (1 - p)^T = confidence``."""
        if not 0.0 < confidence < 1.0:
            raise ParameterError(f"confidence must lie in (0, 1), got {confidence!r}")
        return 1.0 - (1.0 - confidence) ** (1.0 / self.trials)

    def to_dict(self) -> dict:
        return {"trials": self.trials, "seed": self.seed, "chunk_size": self.chunk_size,
                "wall_thickness_mm": self.wall_thickness, "printable": self.printable}


@dataclass(frozen=True)
class Densest:
    """The densest unique packings of one enumeration (densest first).

    ``phi`` and ``counts`` of the :data:`KEPT` densest; ``packings`` the same as records.
    """

    particles: int
    trials: int
    valid: int
    failed: int
    unique: int
    phi: tuple[float, ...]
    counts: tuple[int, ...]
    packings: tuple[Packing, ...] = ()

    @property
    def best(self) -> float:
        return self.phi[0] if self.phi else float("nan")

    def miss_probability(self) -> float:
        """Chance that ``trials`` trials miss a packing as frequent as the densest found."""
        return (1.0 - self.counts[0] / self.trials) ** self.trials if self.counts else 1.0

    def to_dict(self) -> dict:
        return {"particles": self.particles, "trials": self.trials, "valid": self.valid,
                "failed": self.failed, "unique": self.unique, "phi": list(self.phi),
                "counts": list(self.counts), "miss_probability": self.miss_probability(),
                "packings": [p.to_dict() for p in self.packings]}

    @classmethod
    def from_dict(cls, data: dict) -> Densest:
        return cls(data["particles"], data["trials"], data["valid"], data["failed"],
                   data["unique"], tuple(data["phi"]), tuple(data["counts"]),
                   tuple(Packing.from_dict(p) for p in data["packings"]))


@dataclass(frozen=True)
class Evaluation:
    """One point of the fit: its shape (None if infeasible) and densest packings.

    ``residuals`` are densest phi minus target, one per disk count; ``objective``
    their sum of squares (infinite for an infeasible point).
    """

    joint_spacing: float
    joint_offset: float
    branch: str
    shape: CellShape | None
    reason: str
    densest: tuple[Densest, ...] = ()
    residuals: tuple[float, ...] = ()

    @property
    def feasible(self) -> bool:
        return self.shape is not None

    @property
    def objective(self) -> float:
        return sum(r * r for r in self.residuals) if self.feasible else math.inf

    def to_dict(self, packings: bool = False) -> dict:
        densest = [d.to_dict() for d in self.densest]
        if not packings:
            for d in densest:
                d.pop("packings")
        return {"joint_spacing": self.joint_spacing, "joint_offset_mm": self.joint_offset,
                "branch": self.branch, "feasible": self.feasible, "reason": self.reason,
                "shape": None if self.shape is None else self.shape.ring_parameters(),
                "densest": densest, "residuals": list(self.residuals),
                "objective": self.objective if self.feasible else None}


def residuals_of(densest: Sequence[Densest], targets: PaperTargets) -> tuple[float, ...]:
    return tuple(d.best - t for d, t in zip(densest, targets.densest_phi, strict=True))


def shape_at(joint_spacing: float, joint_offset: float, branch: str, targets: PaperTargets,
             settings: EvaluationSettings) -> tuple[CellShape | None, str]:
    """The sized shape of a point, or None and the reason it is infeasible."""
    try:
        shape = sized(joint_spacing, joint_offset, targets.free_area_mm2,
                      targets.largest_disk_mm, settings.wall_thickness, branch=branch)
        ring = shape.ring()
        if settings.printable:
            ring.check_hinges_fit()
    except GeometryError as exc:
        return None, str(exc)
    return shape, ""


def _cached_shape(joint_spacing: float, joint_offset: float, branch: str,
                  targets: PaperTargets, settings: EvaluationSettings, cache: Path):
    """:func:`shape_at`, its answer kept in ``cache/shapes`` (sizing is a root search)."""
    inputs = {"joint_spacing": joint_spacing, "joint_offset": joint_offset, "branch": branch,
              "free_area_mm2": targets.free_area_mm2, "largest_disk_mm": targets.largest_disk_mm,
              "wall_thickness_mm": settings.wall_thickness, "printable": settings.printable}
    key = hashlib.sha256(json.dumps(inputs, sort_keys=True).encode()).hexdigest()[:20]
    path = cache / "shapes" / f"{key}.json"
    known = _read(path)
    if known is not None and known.get("inputs") == inputs:
        if known["radii"] is None:
            return None, known["reason"]
        return CellShape(*known["radii"], joint_spacing, joint_offset,
                         settings.wall_thickness), ""
    shape, reason = shape_at(joint_spacing, joint_offset, branch, targets, settings)
    radii = None if shape is None else [shape.inner_radius, shape.outer_radius]
    write_json_atomic(path, {"inputs": inputs, "radii": radii, "reason": reason})
    return shape, reason


def _spec(shape: CellShape, particles: int, settings: EvaluationSettings) -> EnumerationSpec:
    return EnumerationSpec(shape.cell, particles, settings.trials, settings.seed,
                           params=settings.params, chunk_size=settings.chunk_size)


def spec_key(spec: EnumerationSpec) -> str:
    """The cache key of an enumeration: a hash of everything that decides its result."""
    text = json.dumps(spec.to_dict(), sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:20]


def _chunk_file(cache: Path, key: str, start: int) -> Path:
    return cache / key / f"chunk_{start:09d}.json"


def _read(path: Path) -> dict | None:
    try:
        return json.loads(path.read_text())
    except (OSError, json.JSONDecodeError):
        return None  # missing or unreadable: recomputed


def _merge(spec: EnumerationSpec, chunks: list[dict]) -> Densest:
    uniques = UniquePackings(polygon_symmetries(spec.cell.centerline))
    failed = 0
    for chunk in chunks:  # in trial order
        for data in chunk["packings"]:
            uniques.add(Packing.from_dict(data))
        failed += len(chunk["failures"])
    packings = uniques.sorted()[:KEPT]
    valid = sum(uniques.counts)
    return Densest(spec.n_disks, spec.trials, valid, failed, len(uniques),
                   tuple(p.phi for p in packings), tuple(p.count for p in packings),
                   tuple(packings))


def evaluate_points(points: Sequence[tuple[float, float, str]], targets: PaperTargets,
                    settings: EvaluationSettings, cache: str | Path, executor,
                    on_chunk=None) -> list[Evaluation]:
    """Evaluate the points (joint spacing, joint offset in mm, branch), all trials at once.

    Parameters
    ----------
    points : sequence of (float, float, str)
        The branch is one of :data:`multiscale.geometry.shape.BRANCHES`.
    targets : PaperTargets
    settings : EvaluationSettings
    cache : path
        Directory of the cached chunks and results (one sub-directory per enumeration).
    executor
        From :func:`multiscale.parallel.make_executor`.
    on_chunk : callable, optional
        Called with the number of trials of every chunk computed (progress).

    Returns
    -------
    list of Evaluation, in the order of ``points``.
    """
    cache = Path(cache)
    shapes = [_cached_shape(float(s), float(o), b, targets, settings, cache)
              for s, o, b in points]
    specs, results = {}, {}
    for shape, _ in shapes:
        if shape is None:
            continue
        for n in targets.particles:
            spec = _spec(shape, n, settings)
            key = spec_key(spec)
            specs[key] = spec
            done = _read(cache / key / "result.json")
            if done is not None:
                results[key] = Densest.from_dict(done)
    tasks = []
    for key, spec in specs.items():
        if key in results:
            continue
        data = spec.to_dict()
        for start, stop in spec.chunks():
            chunk = _read(_chunk_file(cache, key, start))
            if chunk is None or chunk.get("stop") != stop:
                tasks.append((key, data, start, stop))
    log.info("%d enumerations, %d cached; %d chunks to run", len(specs), len(results),
             len(tasks))
    for i, chunk in executor.map_unordered(run_chunk, [t[1:] for t in tasks]):
        write_json_atomic(_chunk_file(cache, tasks[i][0], chunk["start"]), chunk)
        if on_chunk is not None:
            on_chunk(chunk["stop"] - chunk["start"])
    for key, spec in specs.items():
        if key in results:
            continue
        chunks = [_read(_chunk_file(cache, key, start)) for start, _ in spec.chunks()]
        if any(c is None for c in chunks):
            raise ConfigError(f"a chunk of the enumeration in {str(cache / key)!r} vanished "
                                 "during the run; run the same command again")
        results[key] = _merge(spec, chunks)
        write_json_atomic(cache / key / "result.json", results[key].to_dict())
    out = []
    for (s, o, b), (shape, reason) in zip(points, shapes, strict=True):
        if shape is None:
            out.append(Evaluation(float(s), float(o), b, None, reason))
            continue
        densest = tuple(results[spec_key(_spec(shape, n, settings))] for n in targets.particles)
        out.append(Evaluation(float(s), float(o), b, shape, "", densest,
                              residuals_of(densest, targets)))
    return out
