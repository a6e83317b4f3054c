"""``multiscale study FILE --out DIR``: run a study file (one per figure of the paper)."""

from __future__ import annotations

import json
import sys

__all__ = ["add_parallel_arguments", "print_result", "register", "run_spec", "start_line"]


def _duration(seconds: float) -> str:
    if seconds < 90:
        return f"{seconds:.0f} s"
    if seconds < 5400:
        return f"{seconds / 60:.0f} min"
    return f"{seconds / 3600:.1f} h"


def start_line(spec, out, workers: int = 1) -> str:
    """One line: what will run, where, on how many workers, and roughly how long."""
    from multiscale.studies.runner import rough_duration_s

    low, high = rough_duration_s(spec)
    n = len(spec.configurations)
    realisations = sum(c.realisations.bulk for c in spec.configurations)
    on = f" on {workers} workers" if workers > 1 else ""
    return (f"multiscale: {spec.title}: {n} configuration{'s' if n > 1 else ''}, "
            f"{realisations} realisation{'s' if realisations > 1 else ''}, "
            f"{spec.n_ramps()} ramps, {spec.n_load_steps()} load steps into {out}{on}; "
            f"roughly {_duration(low / workers)} to {_duration(high / workers)} (ramps "
            "saved there by an earlier run with the same settings are reused)")


def print_result(result, as_json: bool) -> None:
    """The table, the verdict on the paper's trends, the caveats, and where the files are."""
    if as_json:
        print(json.dumps(result.table(), indent=2))
        return
    reused = f", {result.reused} ramps reused" if result.reused else ""
    print(f"{result.spec.title}  ({result.seconds:.1f} s{reused})")
    confs = result.analysis.configurations
    ensemble = any(c.n_bulk > 1 for c in confs)
    if ensemble:
        print("ensemble means (± sample standard deviation; n: bulk, shear realisations)")
    print(f"{'configuration':<22} {'P (MPa)':>8} {'P/E':>10} {'B/E':>10} {'G/E':>10} "
          f"{'G/B':>10} {'R^2 G':>6}")
    for conf in confs:
        for r in conf.rows:
            print(f"{conf.name:<22} {r.mean('pressure_mpa'):>8g} "
                  f"{r.mean('pressure_over_E'):>10.3g} {r.mean('B_over_E'):>10.3g} "
                  f"{r.mean('G_over_E'):>10.3g} {r.mean('G_over_B'):>10.3g} "
                  f"{r.mean('G_fit_r2'):>6.2f}")
            if ensemble:
                print(f"{'± std':>31} {r['pressure_over_E'].std:>10.2g} "
                      f"{r['B_over_E'].std:>10.2g} {r['G_over_E'].std:>10.2g} "
                      f"{r['G_over_B'].std:>10.2g}  n = {r['B_over_E'].n}, "
                      f"{r['G_over_E'].n}")
    print("verdict on the paper's trends:")
    for claim in result.analysis.verdict.claims:
        print(f"  {claim.line()}")
    if ensemble:
        for line in result.analysis.verdict.table_lines():
            print(f"  {line}")
    for caveat in result.analysis.verdict.caveats:
        print(caveat)
    from multiscale.studies.report import drawn_figures

    figures = [str(result.out / f"{name}.png")
               for name in drawn_figures(result.analysis, result.spec.output.figures)]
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
    workers, scheduler = _workers(args, spec)
    if not quiet:
        print(start_line(spec, args.out, 1 if scheduler else workers), file=sys.stderr,
              flush=True)
    result = run_study(spec, args.out, progress=progress, workers=workers,
                       scheduler=scheduler)
    print_result(result, args.json)
    return 0


def _workers(args, spec) -> tuple[int, str | None]:
    """``--workers`` (default: the cores, at most one per realisation) and ``--scheduler``."""
    import os

    from multiscale.errors import ParameterError

    scheduler = getattr(args, "scheduler", None)
    workers = getattr(args, "workers", None)
    if workers is not None and (isinstance(workers, bool) or workers < 1):
        raise ParameterError(f"--workers {workers}: give an integer >= 1, e.g. --workers 2")
    tasks = sum(c.realisations.bulk for c in spec.configurations)
    return min(workers or os.cpu_count() or 1, tasks), scheduler


def add_parallel_arguments(p) -> None:
    """``--workers`` and ``--scheduler``: where the realisations run (one task each)."""
    p.add_argument("--workers", type=int, default=None,
                   help="local worker processes, one realisation each at a time (default: "
                        "all cores, at most one per realisation; 1: in this process; the "
                        "results do not depend on it)")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="run the realisations on a Dask distributed cluster (needs the dask "
                        "extra; the workers need the FEM calibration cache, or compute it)")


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
                   help='print {"configurations": {NAME: [row, ...]}, "realisations": '
                        '{NAME: {"bulk", "shear", "seeds"}}, "verdict": [...], '
                        '"caveats": [...]} (rows: ensemble means, NAME_std, NAME_n)')
    add_parallel_arguments(p)
    p.set_defaults(func=_run)
