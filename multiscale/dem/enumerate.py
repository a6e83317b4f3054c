"""Enumeration of the unique jammed packings of N disks in a cell.

Many trials of the jamming protocol, trial i seeded by ``trial_seed(seed, i)``,
so that any subset of trials can be rerun exactly. Trials run in fixed chunks
(``chunk_size`` consecutive trials); each finished chunk is written to
``OUT/chunks/`` atomically, with its packings already grouped. The final
result merges the chunks in trial order, so it depends neither on the number
of workers nor on the engine, and a run killed at any moment resumes with the
same command, having lost at most the chunks in flight.

Layout of ``OUT``: ``run.json`` (what is being computed), ``chunks/*.json``,
``packings.json`` (unique configurations, densest first) and ``summary.json``.
"""

from __future__ import annotations

import json
import logging
import time
from collections import Counter
from dataclasses import asdict, dataclass, field
from pathlib import Path

from tqdm import tqdm

from multiscale import __version__
from multiscale._validate import integer_at_least
from multiscale.dem.fire import FireParams
from multiscale.dem.jamming import JammingParams, jam, trial_seed
from multiscale.dem.packing import Packing, write_packings
from multiscale.dem.unique import UniquePackings
from multiscale.errors import ConfigError, ParameterError
from multiscale.geometry import Cell
from multiscale.geometry.symmetry import polygon_symmetries
from multiscale.io.json import write_json_atomic

__all__ = ["EnumerationResult", "EnumerationSpec", "enumerate_packings", "run_chunk"]

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class EnumerationSpec:
    """What an enumeration computes; equal specs give equal results."""

    cell: Cell
    n_disks: int
    trials: int
    seed: int = 0
    radius_ratios: tuple[float, ...] | None = None
    params: JammingParams = field(default_factory=JammingParams)
    chunk_size: int = 200

    def __post_init__(self):
        integer_at_least("particles", self.n_disks, 1)
        integer_at_least("trials", self.trials, 1)
        integer_at_least("seed", self.seed, 0)
        integer_at_least("chunk_size", self.chunk_size, 1)
        if self.radius_ratios is not None:
            object.__setattr__(self, "radius_ratios", tuple(float(r) for r in self.radius_ratios))
            if len(self.radius_ratios) != self.n_disks:
                raise ParameterError(f"{len(self.radius_ratios)} radius ratios for "
                                     f"{self.n_disks} particles; give one per particle")

    def to_dict(self) -> dict:
        params = asdict(self.params)
        return {
            "particles": self.n_disks,
            "trials": self.trials,
            "seed": self.seed,
            "radius_ratios": list(self.radius_ratios) if self.radius_ratios else None,
            "chunk_size": self.chunk_size,
            "cell": {"vertices_mm": self.cell.centerline.vertices.tolist(),
                     "wall_thickness_mm": self.cell.wall_thickness},
            "params": params,
        }

    @classmethod
    def from_dict(cls, data: dict) -> EnumerationSpec:
        params = dict(data["params"])
        params["fire"] = FireParams(**params["fire"])
        cell = Cell.from_vertices(data["cell"]["vertices_mm"], data["cell"]["wall_thickness_mm"])
        return cls(cell, data["particles"], data["trials"], data["seed"],
                   data["radius_ratios"], JammingParams(**params), data["chunk_size"])

    def chunks(self) -> list[tuple[int, int]]:
        return [(s, min(s + self.chunk_size, self.trials))
                for s in range(0, self.trials, self.chunk_size)]


def run_chunk(spec_data: dict, start: int, stop: int) -> dict:
    """Run trials ``start .. stop-1``; their packings grouped, and the failures.

    Takes the spec as plain data so that it travels to any worker.
    """
    spec = EnumerationSpec.from_dict(spec_data)
    uniques = UniquePackings(polygon_symmetries(spec.cell.centerline))
    failures = []
    work = Counter()
    t0 = time.perf_counter()
    for i in range(start, stop):
        r = jam(spec.cell, spec.n_disks, seed=trial_seed(spec.seed, i),
                radius_ratios=spec.radius_ratios, params=spec.params, trial=i)
        work["fire_steps"] += r.fire_steps
        work["growth_steps"] += r.growth_steps
        if r.valid:
            uniques.add(r.to_packing())
        else:
            failures.append([i, r.reason])
    return {
        "start": start, "stop": stop,
        "packings": [p.with_count(c).to_dict() for p, c in zip(uniques.representatives,
                                                               uniques.counts, strict=True)],
        "failures": failures,
        "seconds": time.perf_counter() - t0,
        "work": dict(work),
    }


@dataclass(frozen=True, eq=False)
class EnumerationResult:
    """Unique packings (densest first) and the run's summary."""

    packings: list[Packing]
    summary: dict


def _chunk_path(out: Path, start: int) -> Path:
    return out / "chunks" / f"chunk_{start:09d}.json"


def _read_chunk(path: Path) -> dict | None:
    try:
        return json.loads(path.read_text())
    except (OSError, json.JSONDecodeError):
        return None  # an unreadable chunk is recomputed


def _check_run_file(out: Path, spec: EnumerationSpec) -> None:
    run_file = out / "run.json"
    wanted = spec.to_dict()
    if run_file.exists():
        try:
            existing = json.loads(run_file.read_text())
        except (OSError, json.JSONDecodeError) as exc:
            raise ConfigError(f"{str(run_file)!r} is unreadable ({exc}); remove it or use "
                              "another --out") from None
        if existing.get("spec") != json.loads(json.dumps(wanted)):
            raise ConfigError(f"{str(out)!r} holds a different enumeration (see run.json); "
                              "give the same options to resume it, or another --out")
    else:
        write_json_atomic(run_file, {"spec": wanted, "version": __version__})


def merge_chunks(spec: EnumerationSpec, chunks: list[dict]) -> tuple[UniquePackings, list]:
    """Group the chunks' packings in trial order."""
    uniques = UniquePackings(polygon_symmetries(spec.cell.centerline))
    failures = []
    for chunk in sorted(chunks, key=lambda c: c["start"]):
        for data in chunk["packings"]:
            uniques.add(Packing.from_dict(data))
        failures.extend(chunk["failures"])
    return uniques, failures


def enumerate_packings(spec: EnumerationSpec, out: str | Path, executor,
                       progress: bool = False) -> EnumerationResult:
    """Run (or resume) an enumeration into ``out``; writes packings.json and summary.json."""
    t0 = time.perf_counter()
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    _check_run_file(out, spec)
    done: dict[int, dict] = {}
    for start, stop in spec.chunks():
        path = _chunk_path(out, start)
        if path.exists():
            chunk = _read_chunk(path)
            if chunk is not None and chunk.get("stop") == stop:
                done[start] = chunk
    todo = [(s, e) for s, e in spec.chunks() if s not in done]
    resumed = sum(c["stop"] - c["start"] for c in done.values())
    log.info("enumeration of %d disks: %d trials done, %d to go", spec.n_disks, resumed,
             spec.trials - resumed)
    live = UniquePackings(polygon_symmetries(spec.cell.centerline))
    for chunk in done.values():
        for data in chunk["packings"]:
            live.add(Packing.from_dict(data))
    bar = tqdm(total=spec.trials, initial=resumed, disable=not progress, unit="trial",
               desc=f"N={spec.n_disks}")
    spec_data = spec.to_dict()
    new_trials = 0
    try:
        tasks = [(spec_data, s, e) for s, e in todo]
        for i, chunk in executor.map_unordered(run_chunk, tasks):
            write_json_atomic(_chunk_path(out, todo[i][0]), chunk)
            done[chunk["start"]] = chunk
            for data in chunk["packings"]:
                live.add(Packing.from_dict(data))
            n = chunk["stop"] - chunk["start"]
            new_trials += n
            bar.update(n)
            rate = new_trials / max(time.perf_counter() - t0, 1e-9)
            bar.set_postfix(unique=len(live), per_s=f"{rate:.0f}")
    finally:
        bar.close()
    uniques, failures = merge_chunks(spec, list(done.values()))
    packings = uniques.sorted()
    seconds = time.perf_counter() - t0
    valid = sum(p.count for p in packings)
    reasons = Counter(reason for _, reason in failures)
    new_valid = sum(sum(d["count"] for d in done[s]["packings"]) for s, _ in todo)
    summary = {
        "particles": spec.n_disks,
        "trials": spec.trials,
        "valid": valid,
        "failed": len(failures),
        "failures_by_reason": dict(sorted(reasons.items())),
        "failed_trials": [[int(i), r] for i, r in sorted(failures)][:1000],
        "unique": len(packings),
        "phi": [p.phi for p in packings],
        "counts": [p.count for p in packings],
        "seed": spec.seed,
        "chunk_size": spec.chunk_size,
        "radius_ratios": list(spec.radius_ratios) if spec.radius_ratios else None,
        "seconds": seconds,
        "trials_this_run": new_trials,
        "resumed_trials": resumed,
        "packings_per_second": new_valid / seconds if seconds > 0 else 0.0,
        "trials_per_second": new_trials / seconds if seconds > 0 else 0.0,
        "engine": executor.engine,
        "workers": executor.workers,
        "cell": spec.to_dict()["cell"],
        "version": __version__,
    }
    write_packings(out / "packings.json", packings)
    write_json_atomic(out / "summary.json", summary)
    log.info("%d unique packings from %d valid trials (%d failed) in %.1f s", len(packings),
             valid, len(failures), seconds)
    return EnumerationResult(packings, summary)

