"""``multiscale fit-cell``: the ring shape consistent with the paper's packing fractions."""

from __future__ import annotations

import json
from pathlib import Path

__all__ = ["register", "preset_toml"]

#: Rough seconds per trial and worker for N disks (as ``multiscale enumerate``).
SECONDS_PER_TRIAL_PER_DISK2 = 2e-4


def _pair(text: str, option: str) -> tuple[float, float]:
    from multiscale.errors import ParameterError

    try:
        lo, hi = (float(v) for v in text.split(","))
    except ValueError:
        raise ParameterError(f"{option} must be two comma-separated numbers LOW,HIGH, got "
                             f"{text!r}") from None
    return lo, hi


def _numbers(text: str, option: str, kind=float) -> tuple:
    from multiscale.errors import ParameterError

    try:
        return tuple(kind(v) for v in text.split(","))
    except ValueError:
        raise ParameterError(f"{option} must be comma-separated numbers, got {text!r}"
                             ) from None


def _grid(text: str) -> tuple[int, int]:
    from multiscale.errors import ParameterError

    try:
        a, b = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise ParameterError(f"--grid must be NSxNO (points along spacing x offset), e.g. 5x7, "
                             f"got {text!r}") from None
    return a, b


def preset_toml(result) -> str:
    """The fitted ring as a ``--config`` file (TOML), saying how it was inferred."""
    best = result.best
    p = best.shape.ring_parameters()
    phis = ", ".join(f"{n} disks {d.best:.4f} (target {t:g})" for n, d, t in zip(
        result.targets.particles, best.densest, result.targets.densest_phi, strict=True))
    return "\n".join([
        "# The paper's cell as inferred by `multiscale fit-cell` (Pashine et al. 2023 publish",
        "# no dimensions): radii from the single-disk packing fractions, joints fitted to the",
        f"# densest jammed packings ({result.evaluation.trials} trials per count): {phis}.",
        "# An inference, not the paper's drawing; see docs/fit_cell.md.",
        f"n_cells = {p['n_cells']}",
        f"inner_radius = {p['inner_radius']:.4f}   # mm",
        f"outer_radius = {p['outer_radius']:.4f}   # mm, outer corner nodes",
        f"outer_segments = {p['outer_segments']}",
        f"joint_spacing = {p['joint_spacing']:.6f}   # middle outer element's share of 22.5 deg",
        f"joint_offset = {p['joint_offset']:.4f}   # mm, joints beyond outer_radius",
        f"wall_thickness = {p['wall_thickness']:g}   # mm",
        "",
    ])


def _confirm(args, result, out: Path, executor) -> dict:
    """Enumerate the best shape with more trials: no denser packing missed, and galleries."""
    from multiscale.dem.enumerate import EnumerationSpec, enumerate_packings
    from multiscale.figures.packings import gallery

    confirmed = {}
    for n in result.targets.particles:
        spec = EnumerationSpec(result.best.shape.cell, n, args.confirm_trials, args.seed)
        where = out / "best" / f"N{n}"
        enum = enumerate_packings(spec, where, executor, progress=args.progress)
        gallery(enum.packings, where / "gallery.png",
                title=f"{n} disks, fitted cell: {len(enum.packings)} unique packings")
        confirmed[str(n)] = {"trials": args.confirm_trials, "unique": len(enum.packings),
                             "phi": [p.phi for p in enum.packings[:5]],
                             "counts": [p.count for p in enum.packings[:5]],
                             "failed": enum.summary["failed"]}
    return confirmed


def _report(result, confirmed: dict) -> str:
    b = result.best
    p = b.shape
    ring = p.ring()
    lines = [
        f"fitted cell ({b.branch}): inner_radius {p.inner_radius:.3f} mm, outer_radius "
        f"{p.outer_radius:.3f} mm, joint_spacing {p.joint_spacing:.4f}, joint_offset "
        f"{p.joint_offset:.3f} mm, wall {p.wall_thickness:g} mm",
        f"  free area {ring.cell_free_area:.2f} mm2, largest disk {ring.largest_disk_diameter:.3f}"
        " mm, single-disk phi " + ", ".join(
            f"{d:g} mm {ring.packing_fraction(d):.4f}" for d in result.targets.single_disk_mm),
    ]
    for d, t, r in zip(b.densest, result.targets.densest_phi, b.residuals, strict=True):
        lines.append(f"  densest {d.particles}-disk phi {d.best:.4f} (target {t:g}, residual "
                     f"{r:+.4f}); next {', '.join(f'{x:.4f}' for x in d.phi[1:3])}")
    if result.std is not None:
        lines.append(f"  uncertainty from the paper's rounding (+-0.0005 in phi): spacing "
                     f"+-{result.std[0]:.3g}, offset +-{result.std[1]:.3g} mm")
    reach = result.to_dict()["largest_densest_phi_seen"]
    lines.append("  largest densest phi over the printable shapes evaluated: " + ", ".join(
        f"{n} disks {v:.4f}" for n, v in reach.items()))
    c = result.counts
    lines.append(f"  {sum(c.values())} evaluations ({c['grid']} grid, {c['refinement']} "
                 f"Nelder-Mead, {c['derivatives']} derivatives), {result.evaluation.trials} "
                 f"trials per disk count, in {result.seconds:.0f} s; a packing reached by "
                 f">= {100 * result.evaluation.detectable_fraction(0.99):.2g} % of the trials is "
                 "found with probability 0.99")
    for n, conf in confirmed.items():
        lines.append(f"  check with {conf['trials']} trials, {n} disks: densest "
                     f"{', '.join(f'{x:.4f}' for x in conf['phi'][:3])} "
                     f"(counts {', '.join(map(str, conf['counts'][:3]))})")
    return "\n".join(lines)


def _run(args) -> int:
    from multiscale.commands._common import progress_bar, start_message
    from multiscale.fit import EvaluationSettings, FitSettings, PaperTargets, fit_cell
    from multiscale.io._atomic import write_atomic
    from multiscale.io.json import write_json_atomic
    from multiscale.io.paths import check_output_dir, output_lock
    from multiscale.parallel import make_executor

    out = check_output_dir(args.out, "--out")
    targets = PaperTargets(particles=_numbers(args.particles, "--particles", int),
                           densest_phi=_numbers(args.densest_phi, "--densest-phi"),
                           largest_disk_mm=args.largest_disk)
    settings = FitSettings(_pair(args.spacing_bounds, "--spacing-bounds"),
                           _pair(args.offset_bounds, "--offset-bounds"), _grid(args.grid),
                           args.max_refinements, branches=tuple(args.branches.split(",")))
    evaluation = EvaluationSettings(args.trials, args.seed, args.chunk_size,
                                    args.wall_thickness, not args.allow_unprintable)
    executor = make_executor(args.workers, args.scheduler)
    evaluations = (settings.grid[0] * settings.grid[1] * len(settings.branches)
                   + settings.max_refinements + 4)
    trials = args.trials * len(targets.particles) * evaluations
    seconds = (SECONDS_PER_TRIAL_PER_DISK2 * args.trials * sum(n * n for n in targets.particles)
               * evaluations / executor.workers)
    start_message(args, f"fit of the cell to phi {args.densest_phi} ({args.particles} disks): "
                        f"up to {evaluations} evaluations of {args.trials} trials per count on "
                        f"{executor.workers} worker(s), into {out} (cached: a rerun is fast)",
                  seconds)
    out.mkdir(parents=True, exist_ok=True)
    try:
        with output_lock(out, "fit"), progress_bar(args, trials, "fit-cell", "trial") as bar:
            result = fit_cell(targets, settings, evaluation, out, executor, on_chunk=bar.update,
                              cache=args.cache)
            confirmed = _confirm(args, result, out, executor) if args.confirm_trials else {}
    finally:
        executor.close()
    write_atomic(out / "paper_cell.toml", lambda fh: fh.write(preset_toml(result)))
    from multiscale.figures.fit import fit_map
    from multiscale.io.paths import save_or_fallback

    save_or_fallback(out / "fit_map.png", lambda path: fit_map(result, path), "the fit's map")
    data = {**result.to_dict(), "confirmation": confirmed}
    write_json_atomic(out / "fit.json", data)
    if args.json:
        data["best"].pop("densest")  # packings are in fit.json
        print(json.dumps(data, indent=2))
    else:
        print(_report(result, confirmed))
        print(f"wrote {out / 'fit.json'}, {out / 'evaluations.json'}, "
              f"{out / 'paper_cell.toml'} and {out / 'fit_map.png'}")
    return 0


def register(subparsers, common) -> None:
    p = subparsers.add_parser(
        "fit-cell", parents=[common],
        help="infer the cell's shape from the paper's packing fractions",
        description="Find the joint spacing and offset of the ring's outer wall for which the "
                    "densest jammed packings have the given packing fractions, the radii "
                    "following from the single-disk ones (44, 44.5, 45 mm: 0.730, 0.746, "
                    "0.763). Grid, then Nelder-Mead, then central differences; every "
                    "enumeration is cached, so the same command resumes and a finished fit "
                    "reruns in seconds. Writes OUT/fit.json, OUT/evaluations.json, "
                    "OUT/paper_cell.toml (a --config file), OUT/fit_map.png and the galleries "
                    "of the best shape (OUT/best/N*/gallery.png).")
    p.add_argument("--out", required=True, metavar="DIR", help="output directory")
    p.add_argument("--particles", default="6,7", metavar="N1,N2",
                   help="disk counts of the densest packings (default 6,7)")
    p.add_argument("--densest-phi", default="0.699,0.747", metavar="PHI1,PHI2",
                   help="their packing fractions (default the paper's 0.699,0.747)")
    p.add_argument("--largest-disk", type=float, default=45.001, metavar="MM",
                   help="diameter of the largest disk that fits (default 45.001 mm)")
    p.add_argument("--trials", type=int, default=1000,
                   help="trials per disk count and evaluation (default 1000)")
    p.add_argument("--seed", type=int, default=0, help="master seed (default 0)")
    p.add_argument("--grid", default="4x6", metavar="NSxNO",
                   help="grid points along spacing x offset, per branch (default 4x6)")
    p.add_argument("--branches", default="wide,deep", metavar="B1,B2",
                   help="cells of the given area and largest disk to search: wide (the disk "
                        "held between inner and outer wall, like the default ring), deep (the "
                        "disk touching both radial walls); default both")
    p.add_argument("--spacing-bounds", default="0.25,0.55", metavar="LO,HI",
                   help="joint spacing range (default 0.25,0.55)")
    p.add_argument("--offset-bounds", default="-2,34", metavar="LO,HI",
                   help="joint offset range, mm (default -2,34)")
    p.add_argument("--max-refinements", type=int, default=24,
                   help="Nelder-Mead evaluations after the grid (default 24)")
    p.add_argument("--wall-thickness", type=float, default=2.0, metavar="MM",
                   help="wall thickness, held fixed (default 2.0 mm)")
    p.add_argument("--allow-unprintable", action="store_true",
                   help="accept walls too short for their two printed hinges")
    p.add_argument("--confirm-trials", type=int, default=10_000,
                   help="trials of the check enumeration of the best shape (0: none)")
    p.add_argument("--chunk-size", type=int, default=100, help="trials per cached chunk")
    p.add_argument("--cache", metavar="DIR", help="cache directory (default OUT/cache)")
    p.add_argument("--workers", type=int, default=None,
                   help="local worker processes (default: all cores)")
    p.add_argument("--scheduler", metavar="ADDRESS", help="a Dask scheduler's address")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.set_defaults(func=_run)
