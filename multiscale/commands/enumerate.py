"""``multiscale enumerate``: the unique jammed packings of N disks in a cell."""

from __future__ import annotations

import json
from pathlib import Path

__all__ = ["register"]


def _ratios(text: str | None):
    if text is None:
        return None
    from multiscale.errors import ParameterError

    try:
        return tuple(float(v) for v in text.split(","))
    except ValueError:
        raise ParameterError(f"--radius-ratios must be comma-separated numbers, got {text!r}"
                             ) from None


def _run(args) -> int:
    from multiscale.config import cell_from_config
    from multiscale.dem.enumerate import EnumerationSpec, enumerate_packings
    from multiscale.parallel import make_executor

    cell = cell_from_config(args.cell)
    spec = EnumerationSpec(cell, args.particles, args.trials, args.seed,
                           _ratios(args.radius_ratios), chunk_size=args.chunk_size)
    executor = make_executor(args.workers, args.scheduler)
    try:
        result = enumerate_packings(spec, args.out, executor, progress=not args.no_progress)
    finally:
        executor.close()
    out = Path(args.out)
    if args.plot:
        from multiscale.figures.packings import gallery

        gallery(result.packings, out / "gallery.png",
                title=f"{args.particles} disks: {len(result.packings)} unique packings")
    s = result.summary
    if args.json:
        print(json.dumps(s, indent=2))
    else:
        print(f"{s['unique']} unique packings of {s['particles']} disks from {s['trials']} trials "
              f"({s['failed']} failed) in {s['seconds']:.1f} s, "
              f"{s['packings_per_second']:.1f} packings/s")
        for p in result.packings[:20]:
            print(f"  phi = {p.phi:.5f}  count = {p.count}")
        print(f"wrote {out / 'packings.json'} and {out / 'summary.json'}"
              + (f" and {out / 'gallery.png'}" if args.plot else ""))
    return 0


def register(subparsers, common) -> None:
    p = subparsers.add_parser(
        "enumerate", parents=[common], help="all unique jammed packings of N disks in a cell",
        description="Run the paper's jamming protocol from many random starts (trial i seeded "
                    "from --seed and i) and group the jammed packings into unique "
                    "configurations. Results are written as they come; the same command "
                    "resumes an interrupted run.")
    p.add_argument("--particles", type=int, required=True, metavar="N", help="disks per cell")
    p.add_argument("--cell", default="ring", metavar="FILE.toml|ring",
                   help="'ring' (cell of the default ring), a TOML file with vertices = "
                        "[[x, y], ...] and optional wall_thickness (mm), or a TOML file of "
                        "ring parameters")
    p.add_argument("--trials", type=int, default=10_000, help="number of trials (default 10000)")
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
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.set_defaults(func=_run)
