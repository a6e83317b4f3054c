"""``multiscale enumerate``: the unique jammed packings of N disks in a cell."""

from __future__ import annotations

import json
from pathlib import Path

__all__ = ["register"]

#: Rough seconds per trial and worker for N disks: ~2e-4 N^2 s (0.01 s for 7 disks, the
#: README's 10^5 trials in 493 s on 2 workers).
SECONDS_PER_TRIAL_PER_DISK2 = 2e-4
#: Gallery panels listed in the summary printed.
LISTED = 20


def _ratios(text: str | None):
    if text is None:
        return None
    from multiscale.errors import ParameterError

    try:
        return tuple(float(v) for v in text.split(","))
    except ValueError:
        raise ParameterError(f"--radius-ratios must be comma-separated numbers, got {text!r}"
                             ) from None


def _spec(args):
    from multiscale.config import cell_from_config
    from multiscale.dem.enumerate import EnumerationSpec

    cell = cell_from_config(args.cell)
    return EnumerationSpec(cell, args.particles, args.trials, args.seed,
                           _ratios(args.radius_ratios), chunk_size=args.chunk_size)


def _enumerate(args, spec, out: Path, executor):
    from multiscale.commands._common import start_message
    from multiscale.dem.enumerate import enumerate_packings
    from multiscale.io.paths import OutputError

    def started(done: int) -> None:
        seconds = (SECONDS_PER_TRIAL_PER_DISK2 * spec.n_disks**2 * (spec.trials - done)
                   / executor.workers)
        resumed = f" ({done} done before)" if done else ""
        where = {"serial": "in this process",
                 "processes": f"on {executor.workers} worker processes",
                 "dask": f"on {executor.workers} Dask workers"}.get(executor.engine, "")
        start_message(args, f"{spec.trials} trials of {spec.n_disks} disks{resumed} {where}, "
                            f"into {out}", seconds)

    try:
        return enumerate_packings(spec, out, executor, progress=args.progress, on_start=started)
    except OSError as exc:  # a write failed after the checks, e.g. a full disk
        chunks = len(list((out / "chunks").glob("chunk_*.json")))
        raise OutputError(f"writing into {str(out)!r} failed ({exc.strerror or exc}); the "
                          f"{chunks} finished chunk(s) in {str(out / 'chunks')!r} are kept and "
                          "the same command resumes from them once there is space") from None


def _run(args) -> int:
    from multiscale.io.paths import check_output_dir
    from multiscale.parallel import make_executor

    out = check_output_dir(args.out, "--out")
    spec = _spec(args)
    executor = make_executor(args.workers, args.scheduler)
    try:
        result = _enumerate(args, spec, out, executor)
    finally:
        executor.close()
    if args.plot:
        from multiscale.figures.packings import gallery
        from multiscale.io.paths import save_or_fallback

        title = f"{args.particles} disks: {len(result.packings)} unique packings"
        save_or_fallback(out / "gallery.png", lambda p: gallery(result.packings, p, title=title),
                         "the gallery")
    s = result.summary
    if args.json:
        print(json.dumps(s, indent=2))
    else:
        print(f"{s['unique']} unique packings of {s['particles']} disks from {s['trials']} trials "
              f"({s['failed']} failed) in {s['seconds']:.1f} s, "
              f"{s['packings_per_second']:.1f} packings/s")
        for p in result.packings[:LISTED]:
            print(f"  phi = {p.phi:.5f}  count = {p.count}")
        if len(result.packings) > LISTED:
            print(f"  ... and {len(result.packings) - LISTED} more (all in packings.json)")
        print(f"wrote {out / 'packings.json'} and {out / 'summary.json'}"
              + (f" and {out / 'gallery.png'}" if args.plot else ""))
    return 0


def register(subparsers, common) -> None:
    p = subparsers.add_parser(
        "enumerate", parents=[common], help="all unique jammed packings of N disks in a cell",
        description="Run the paper's jamming protocol from many random starts (trial i seeded "
                    "from --seed and i) and group the jammed packings into unique "
                    "configurations. Results are written as they come; the same command "
                    "resumes an interrupted run, and a larger --trials extends a finished one "
                    "(its first trials unchanged). One run at a time writes into --out: a "
                    "second one is refused while the first holds DIR/.lock.")
    p.add_argument("--particles", type=int, required=True, metavar="N",
                   help="disks per cell (at most what fits the cell at the densest packing "
                        "fraction with 1 mm disks: 2406 in the default cell)")
    p.add_argument("--cell", default="ring", metavar="FILE.toml|ring",
                   help="'ring' (cell of the default ring), a TOML file with vertices = "
                        "[[x, y], ...] and optional wall_thickness (mm), or a TOML file of "
                        "ring parameters")
    p.add_argument("--trials", type=int, default=10_000,
                   help="number of trials, streamed in chunks (default 10000)")
    p.add_argument("--seed", type=int, default=0, help="master seed (default 0)")
    p.add_argument("--radius-ratios", metavar="R1,R2,...",
                   help="relative radii, one per disk (polydisperse); equal by default")
    p.add_argument("--workers", type=int, default=None,
                   help="local worker processes (default: all cores)")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="run on a Dask distributed cluster (needs the dask extra)")
    p.add_argument("--chunk-size", type=int, default=200,
                   help="trials per saved chunk (part of the run's identity; default 200)")
    p.add_argument("--out", required=True, metavar="DIR", help="output directory")
    p.add_argument("--plot", action="store_true", help="also draw DIR/gallery.png")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.set_defaults(func=_run)
