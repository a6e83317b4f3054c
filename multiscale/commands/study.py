"""``multiscale study FILE --out DIR``: run a study file (one per figure of the paper)."""

from __future__ import annotations

import json
import sys

__all__ = ["print_result", "register", "run_spec", "start_line"]


def _duration(seconds: float) -> str:
    if seconds < 90:
        return f"{seconds:.0f} s"
    if seconds < 5400:
        return f"{seconds / 60:.0f} min"
    return f"{seconds / 3600:.1f} h"


def start_line(spec, out) -> str:
    """One line: what will run, where, and roughly how long."""
    from multiscale.studies.runner import rough_duration_s

    low, high = rough_duration_s(spec)
    n = len(spec.configurations)
    return (f"multiscale: {spec.title}: {n} configuration{'s' if n > 1 else ''}, "
            f"{spec.n_ramps()} ramps, {spec.n_load_steps()} load steps into {out}; roughly "
            f"{_duration(low)} to {_duration(high)} (ramps saved there by an earlier run "
            "with the same settings are reused)")


def print_result(result, as_json: bool) -> None:
    """The table, the verdict on the paper's trends, the caveats, and where the files are."""
    if as_json:
        print(json.dumps(result.table(), indent=2))
        return
    reused = f", {result.reused} ramps reused" if result.reused else ""
    print(f"{result.spec.title}  ({result.seconds:.1f} s{reused})")
    print(f"{'configuration':<22} {'P (MPa)':>8} {'P/E':>10} {'B/E':>10} {'G/E':>10} "
          f"{'G/B':>10} {'R^2 G':>6}")
    for conf in result.analysis.configurations:
        for r in conf.rows:
            print(f"{conf.name:<22} {r.pressure_mpa:>8g} {r.pressure_over_E:>10.3g} "
                  f"{r.B_over_E:>10.3g} {r.G_over_E:>10.3g} {r.G_over_B:>10.3g} "
                  f"{r.G_fit_r2:>6.2f}")
    print("verdict on the paper's trends:")
    for claim in result.analysis.verdict.claims:
        print(f"  {claim.line()}")
    for caveat in result.analysis.verdict.caveats:
        print(caveat)
    figures = [str(result.out / f"{name}.png") for name in result.spec.output.figures]
    if figures:
        print(f"figures: {', '.join(figures)}")
    print(f"summary: {result.out / 'summary.md'}")


def run_spec(spec, args) -> int:
    """Run a validated spec as the commands do: start line, progress, result."""
    from multiscale.io.paths import check_output_dir
    from multiscale.studies.pipeline import run_study

    check_output_dir(args.out, "--out")
    quiet = getattr(args, "quiet", False)
    progress = getattr(args, "progress", sys.stderr.isatty()) and not quiet
    if not quiet:
        print(start_line(spec, args.out), file=sys.stderr, flush=True)
    print_result(run_study(spec, args.out, progress=progress), args.json)
    return 0


def _run(args) -> int:
    from multiscale.studies.spec import read_study

    return run_spec(read_study(args.file), args)


def register(subparsers, common) -> None:
    p = subparsers.add_parser(
        "study", parents=[common], help="run a study file (TOML): CSV, PNG, VTU, summary.md",
        description="Run every configuration of a study file (studies/*.toml; the file is "
                    "checked before anything runs). Results are written as they come and "
                    "reused when the same command runs again; prints the table, the verdict "
                    "on the paper's trends and the caveats.")
    p.add_argument("file", metavar="FILE.toml")
    p.add_argument("--out", required=True, metavar="DIR")
    p.add_argument("--json", action="store_true",
                   help='print {"configurations": {NAME: [row, ...]}, "verdict": [...], '
                        '"caveats": [...]}')
    p.set_defaults(func=_run)
