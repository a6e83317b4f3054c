"""``multiscale study FILE --out DIR``: run a study file (one per figure of the paper)."""

from __future__ import annotations

import json

__all__ = ["register", "print_result"]


def print_result(result, as_json: bool) -> None:
    if as_json:
        print(json.dumps(result.table(), indent=2))
        return
    print(f"{result.study.title}  ({result.seconds:.1f} s)")
    print(f"{'configuration':<22} {'P/E':>10} {'B/E':>10} {'G/E':>10} {'G/B':>10}")
    for name, rows in result.table()["configurations"].items():
        for r in rows:
            print(f"{name:<22} {r['pressure_over_E']:>10.3g} {r['B_over_E']:>10.3g} "
                  f"{r['G_over_E']:>10.3g} {r['G_over_B']:>10.3g}")
    figures = [str(result.out / n) for n in ("bulk.png", "shear.png", "g_over_b.png")]
    print(f"figures: {', '.join(figures)}")
    print(f"summary: {result.out / 'summary.md'}")


def _run(args) -> int:
    from multiscale.io.paths import check_output_dir
    from multiscale.studies.runner import Study, run_study

    check_output_dir(args.out, "--out")

    study = Study.from_toml(args.file)
    print_result(run_study(study, args.out, progress=args.progress), args.json)
    return 0


def register(subparsers, common) -> None:
    p = subparsers.add_parser(
        "study", parents=[common], help="run a study file (TOML): CSV, PNG, VTU, summary.md",
        description="Run every configuration of a study file; results are written as they "
                    "come and reused when the same command runs again.")
    p.add_argument("file", metavar="FILE.toml")
    p.add_argument("--out", required=True, metavar="DIR")
    p.add_argument("--progress", action="store_true")
    p.add_argument("--json", action="store_true", help="print the table as JSON")
    p.set_defaults(func=_run)
