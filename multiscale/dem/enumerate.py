"""Enumeration of the unique jammed packings of N disks in a cell.

Many trials of the jamming protocol, trial i seeded by ``trial_seed(seed, i)``,
so that any subset of trials can be rerun exactly. Trials run in fixed chunks
(``chunk_size`` consecutive trials); each finished chunk is written to
``OUT/chunks/`` atomically, with its packings already grouped. The final
result merges the chunks in trial order, so it depends neither on the number
of workers nor on the engine, and a run killed at any moment resumes with the
same command, having lost at most the chunks in flight. A larger ``trials``
extends a run: its first trials (and so their chunks) are the same.

Chunks are handed to the executor lazily, a bounded number in flight, and read
back one at a time: memory does not grow with ``trials``. One run at a time
writes into ``OUT`` (``OUT/.lock``); a run that fails before its first chunk
leaves nothing behind.

Layout of ``OUT``: ``run.json`` (what is being computed), ``chunks/*.json``,
``packings.json`` (unique configurations, densest first) and ``summary.json``.
"""

from __future__ import annotations

import json
import logging
import math
import os
import shutil
import time
from collections import Counter
from collections.abc import Callable, Iterator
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
from multiscale.io.paths import output_lock

__all__ = ["EnumerationResult", "EnumerationSpec", "check_memory", "enumerate_packings",
           "max_disks", "run_chunk", "trial_memory_bytes"]

log = logging.getLogger(__name__)

#: Densest packing fraction of disks in the plane (hexagonal), pi / (2 sqrt 3).
DENSEST_PHI = math.pi / (2.0 * math.sqrt(3.0))
#: Smallest disk worth enumerating, mm: a 0.4 mm nozzle prints a 1 mm disk as two
#: perimeters; anything smaller is no longer a printable disk.
MIN_DISK_DIAMETER_MM = 1.0
#: Memory of one trial per disk pair, bytes: the N(N-1)/2 candidate pairs (int64, with
#: their temporaries, ~48 B a pair) and the 2N x 2N Hessian of the stability check
#: (32 N^2 B) come to about 64 N^2 bytes.
BYTES_PER_DISK2 = 64
#: Largest chunk: a chunk is the unit of work saved (and lost when interrupted).
MAX_CHUNK_SIZE = 100_000


def max_disks(cell: Cell, radius_ratios=None) -> int:
    """The most disks of the given relative sizes that fit ``cell`` at a physical packing.

    The smallest disk is :data:`MIN_DISK_DIAMETER_MM` across; the disks' total area
    cannot exceed :data:`DENSEST_PHI` times the cell's free area. For equal disks
    ``floor(0.9069 A_free / (pi/4 * 1 mm^2))``, 2406 in the default ring cell.
    """
    if radius_ratios is None:
        relative_area = 1.0
    else:
        smallest = min(radius_ratios)
        relative_area = sum((r / smallest) ** 2 for r in radius_ratios) / len(radius_ratios)
    one = math.pi / 4.0 * MIN_DISK_DIAMETER_MM**2 * relative_area
    return int(DENSEST_PHI * cell.free_area / one)


def trial_memory_bytes(n_disks: int) -> int:
    """Rough peak memory of one jamming trial of ``n_disks`` disks, bytes."""
    return BYTES_PER_DISK2 * int(n_disks) ** 2


def _physical_memory_bytes() -> int | None:
    try:
        return os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError, AttributeError):  # pragma: no cover - not POSIX
        return None


def check_memory(n_disks: int, workers: int, total_bytes: int | None = None) -> None:
    """Refuse ``n_disks`` whose trials on ``workers`` workers need over half the memory.

    Raises
    ------
    ParameterError
        Naming the memory per trial, the workers and the machine's memory.
    """
    total = _physical_memory_bytes() if total_bytes is None else total_bytes
    if total is None:
        return
    need = trial_memory_bytes(n_disks) * max(int(workers), 1)
    if need > total / 2:
        largest = int(math.sqrt(total / 2 / BYTES_PER_DISK2 / max(int(workers), 1)))
        raise ParameterError(
            f"--particles {n_disks} needs about {trial_memory_bytes(n_disks) / 2**30:.3g} GiB a "
            f"trial (~{BYTES_PER_DISK2} N^2 bytes: all N(N-1)/2 disk pairs and the 2N x 2N "
            f"Hessian), {need / 2**30:.3g} GiB on {workers} worker(s), over half of this "
            f"machine's {total / 2**30:.3g} GiB; give --particles {largest} or fewer, or fewer "
            "--workers")


@dataclass(frozen=True)
class EnumerationSpec:
    """What an enumeration computes; equal specs give equal results.

    Refused at construction: more disks than fit the cell at a physical packing
    (:func:`max_disks`), radius ratios that are not one finite positive value per
    disk, chunks larger than :data:`MAX_CHUNK_SIZE`.
    """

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
        if self.chunk_size > MAX_CHUNK_SIZE:
            raise ParameterError(f"chunk_size must be <= {MAX_CHUNK_SIZE} (a chunk is the work "
                                 f"saved at once and lost when interrupted), got "
                                 f"{self.chunk_size}")
        if self.radius_ratios is not None:
            object.__setattr__(self, "radius_ratios", tuple(float(r) for r in self.radius_ratios))
            if len(self.radius_ratios) != self.n_disks:
                raise ParameterError(f"{len(self.radius_ratios)} radius ratios for "
                                     f"{self.n_disks} particles; give one per particle")
            if not all(math.isfinite(r) and r > 0.0 for r in self.radius_ratios):
                raise ParameterError(f"radius ratios must be finite and > 0, got "
                                     f"{list(self.radius_ratios)}")
        largest = max_disks(self.cell, self.radius_ratios)
        if self.n_disks > largest:
            raise ParameterError(
                f"--particles {self.n_disks} cannot fit the cell: its free area "
                f"{self.cell.free_area:.4g} mm^2 holds at most {largest} disks of "
                f"{MIN_DISK_DIAMETER_MM:g} mm or more (the smallest printable disk) at the "
                f"densest packing fraction pi/(2 sqrt 3) = {DENSEST_PHI:.4f}; give "
                f"--particles {largest} or fewer")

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

    def chunks(self) -> Iterator[tuple[int, int]]:
        """``(start, stop)`` of every chunk in trial order, lazily (there may be 10^10)."""
        for start in range(0, self.trials, self.chunk_size):
            yield start, min(start + self.chunk_size, self.trials)

    def chunk_stop(self, start: int) -> int:
        return min(start + self.chunk_size, self.trials)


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
    """Write ``run.json``, or check that ``out`` holds this enumeration (or fewer trials of it).

    A run of fewer trials with the same options is extended: ``run.json`` takes the
    larger number. A run of more trials, or of other options, is refused.
    """
    run_file = out / "run.json"
    wanted = json.loads(json.dumps(spec.to_dict()))
    if run_file.exists():
        try:
            existing = json.loads(run_file.read_text())["spec"]
        except (OSError, json.JSONDecodeError, KeyError, TypeError) as exc:
            raise ConfigError(f"{str(run_file)!r} is unreadable ({exc}); remove it or use "
                              "another --out") from None
        differ = sorted(k for k in set(wanted) | set(existing) if k != "trials"
                        and wanted.get(k) != existing.get(k))
        if differ:
            raise ConfigError(f"{str(out)!r} holds a different enumeration (options that "
                              f"differ: {', '.join(differ)}; see run.json); give the same options "
                              "to resume or extend it, or another --out")
        held = int(existing.get("trials", 0))
        if spec.trials < held:
            raise ConfigError(f"{str(out)!r} holds an enumeration of {held} trials; give "
                              f"--trials {held} to resume it or more to extend it, or another "
                              "--out")
        if spec.trials == held:
            return
        log.info("extending the enumeration in %s from %d to %d trials", out, held, spec.trials)
    write_json_atomic(run_file, {"spec": wanted, "version": __version__})


def _finished_chunks(out: Path, spec: EnumerationSpec) -> set[int]:
    """The starts of the chunks of ``spec`` already on disk."""
    done = set()
    for path in sorted((out / "chunks").glob("chunk_*.json")):
        try:
            start = int(path.stem.removeprefix("chunk_"))
        except ValueError:
            continue
        if start % spec.chunk_size or start >= spec.trials:
            continue
        chunk = _read_chunk(path)
        if chunk is not None and chunk.get("start") == start and \
                chunk.get("stop") == spec.chunk_stop(start):
            done.add(start)
    return done


def _merge(out: Path, spec: EnumerationSpec) -> tuple[UniquePackings, int, Counter, list]:
    """Group every chunk's packings in trial order, reading the chunks one at a time.

    Returns the unique packings, the number of failed trials, the failures by
    reason and the first 1000 failed trials.
    """
    uniques = UniquePackings(polygon_symmetries(spec.cell.centerline))
    reasons, first_failures, n_failed = Counter(), [], 0
    for start, _ in spec.chunks():
        chunk = _read_chunk(_chunk_path(out, start))
        if chunk is None:
            raise ConfigError(f"chunk {str(_chunk_path(out, start))!r} vanished during the run; "
                              "run the same command again to recompute it")
        for data in chunk["packings"]:
            uniques.add(Packing.from_dict(data))
        for i, reason in chunk["failures"]:
            n_failed += 1
            reasons[reason] += 1
            if len(first_failures) < 1000:
                first_failures.append([int(i), reason])
    return uniques, n_failed, reasons, first_failures


def _remove_leftovers(out: Path, created_dir: bool, created_run: bool) -> None:
    """After a run that wrote no chunk: remove what it created, so a corrected command works."""
    if any((out / "chunks").glob("chunk_*.json")):
        return
    if created_dir:
        shutil.rmtree(out, ignore_errors=True)
    elif created_run:
        for name in ("run.json", ".lock"):
            (out / name).unlink(missing_ok=True)
        if (out / "chunks").is_dir() and not any((out / "chunks").iterdir()):
            (out / "chunks").rmdir()


def enumerate_packings(spec: EnumerationSpec, out: str | Path, executor,
                       progress: bool = False,
                       on_start: Callable[[int], None] | None = None) -> EnumerationResult:
    """Run, resume or extend an enumeration into ``out``; writes packings.json and summary.json.

    Refused before any trial runs: trials that need more memory than the machine
    has (:func:`check_memory`), a directory holding another enumeration (or more
    trials of this one), and a directory another run is writing into
    (``OUT/.lock``). A run that fails before its first chunk is written removes
    what it created.

    Parameters
    ----------
    spec : EnumerationSpec
    out : path
        The run's directory.
    executor
        From :func:`multiscale.parallel.make_executor`.
    progress : bool
        Draw a tqdm bar on stderr.
    on_start : callable, optional
        Called with the number of trials already done, once the checks have passed
        and just before the trials start (e.g. to say how long the rest will take).
    """
    if executor.engine in ("serial", "processes"):
        check_memory(spec.n_disks, executor.workers)
    out = Path(out)
    created_dir = not out.exists()
    created_run = not (out / "run.json").exists()
    out.mkdir(parents=True, exist_ok=True)
    with output_lock(out, "enumeration"):
        try:
            return _enumerate(spec, out, executor, progress, on_start)
        except BaseException:
            _remove_leftovers(out, created_dir, created_run)
            raise


def _enumerate(spec: EnumerationSpec, out: Path, executor, progress: bool,
               on_start: Callable[[int], None] | None) -> EnumerationResult:
    t0 = time.perf_counter()
    _check_run_file(out, spec)
    done = _finished_chunks(out, spec)
    resumed = sum(spec.chunk_stop(s) - s for s in done)
    log.info("enumeration of %d disks: %d trials done, %d to go", spec.n_disks, resumed,
             spec.trials - resumed)
    if on_start is not None:
        on_start(resumed)
    spec_data = spec.to_dict()
    tasks = ((spec_data, s, e) for s, e in spec.chunks() if s not in done)
    live = UniquePackings(polygon_symmetries(spec.cell.centerline))
    bar = tqdm(total=spec.trials, initial=resumed, disable=not progress, unit="trial",
               desc=f"N={spec.n_disks}")
    new_trials = new_valid = 0
    try:
        for _, chunk in executor.map_unordered(run_chunk, tasks):
            write_json_atomic(_chunk_path(out, chunk["start"]), chunk)
            for data in chunk["packings"]:
                live.add(Packing.from_dict(data))
                new_valid += data["count"]
            n = chunk["stop"] - chunk["start"]
            new_trials += n
            bar.update(n)
            rate = new_trials / max(time.perf_counter() - t0, 1e-9)
            bar.set_postfix(unique=len(live), per_s=f"{rate:.0f}")
    finally:
        bar.close()
    uniques, n_failed, reasons, first_failures = _merge(out, spec)
    packings = uniques.sorted()
    seconds = time.perf_counter() - t0
    valid = sum(p.count for p in packings)
    summary = {
        "particles": spec.n_disks,
        "trials": spec.trials,
        "valid": valid,
        "failed": n_failed,
        "failures_by_reason": dict(sorted(reasons.items())),
        "failed_trials": first_failures,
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
        "cell": spec_data["cell"],
        "version": __version__,
    }
    write_packings(out / "packings.json", packings)
    write_json_atomic(out / "summary.json", summary)
    log.info("%d unique packings from %d valid trials (%d failed) in %.1f s", len(packings),
             valid, n_failed, seconds)
    return EnumerationResult(packings, summary)
