"""Wall time of the whole ``multiscale fit-cell`` (the issue's target: under 30 min on 2 cores).

Runs the command as a user does (start-up, worker processes, cache writes, the check
enumeration of the best shape and its galleries included) into ``--out``, then runs it
again on the same directory to time the cached rerun. Prints one line per run: wall
seconds, CPU seconds of the whole process tree (steadier than the wall clock on a
shared machine), the load average before and after, and the number of evaluations
and trials from ``OUT/fit.json``.

    python benchmarks/bench_fit_cell.py --out DIR [--workers 2] [--cache DIR]
        [-- extra fit-cell options]
    python benchmarks/bench_fit_cell.py --out DIR --cache DIR --account-only

It also sums the CPU time that every chunk of the fit's enumerations measured in its
worker: the fit's cost from a cold cache on an idle machine is that sum over the
number of workers (plus the check enumeration), even when a part of the cache came
from an earlier, interrupted run.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import time
from pathlib import Path


def run(out: Path, workers: int, extra: list[str]) -> dict:
    cmd = [sys.executable, "-m", "multiscale", "fit-cell", "--out", str(out), "--workers",
           str(workers), "--no-progress", *extra]
    load0 = os.getloadavg()
    cpu0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True)
    seconds = time.perf_counter() - t0
    cpu1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    if proc.returncode != 0:
        raise SystemExit(f"fit-cell failed ({proc.returncode}): {proc.stderr.strip()}")
    fit = json.loads((out / "fit.json").read_text())
    evaluations = sum(fit["evaluations"].values())
    n_counts = len(fit["targets"]["particles"])
    confirm = sum(c["trials"] for c in fit["confirmation"].values())
    return {"seconds": seconds,
            "cpu_s": (cpu1.ru_utime + cpu1.ru_stime) - (cpu0.ru_utime + cpu0.ru_stime),
            "load_before": load0[0], "load_after": os.getloadavg()[0],
            "evaluations": fit["evaluations"],
            "trials_per_evaluation_and_count": fit["evaluation"]["trials"],
            "fit_trials": evaluations * n_counts * fit["evaluation"]["trials"],
            "confirmation_trials": confirm, "report": proc.stdout}


def chunk_cpu_seconds(out: Path, cache: Path) -> dict:
    """CPU seconds of the trials behind every evaluation of ``OUT/evaluations.json``, as each
    chunk measured them in its worker: the cost of the fit from a cold cache, whatever part of
    it an earlier (interrupted) run had already computed."""
    from multiscale.fit.evaluate import EvaluationSettings, _spec, spec_key
    from multiscale.geometry.shape import CellShape

    fit = json.loads((out / "fit.json").read_text())
    settings = EvaluationSettings(fit["evaluation"]["trials"], fit["evaluation"]["seed"],
                                  fit["evaluation"]["chunk_size"],
                                  fit["evaluation"]["wall_thickness_mm"])
    keys = set()
    for e in json.loads((out / "evaluations.json").read_text()):
        if not e["feasible"]:
            continue
        p = e["shape"]
        shape = CellShape(p["inner_radius"], p["outer_radius"], p["joint_spacing"],
                          p["joint_offset"], p["wall_thickness"], p["n_cells"])
        for n in fit["targets"]["particles"]:
            keys.add(spec_key(_spec(shape, n, settings)))
    seconds = trials = 0
    for key in keys:
        for chunk in (cache / key).glob("chunk_*.json"):
            data = json.loads(chunk.read_text())
            seconds += data["seconds"]
            trials += data["stop"] - data["start"]
    check = 0.0
    for summary in (out / "best").glob("N*/summary.json"):
        check += json.loads(summary.read_text())["seconds"]
    return {"enumerations": len(keys), "fit_trials": trials, "fit_cpu_s": seconds,
            "trials_per_cpu_s": trials / seconds if seconds else 0.0,
            "check_wall_s": check}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, required=True)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--cache", type=Path, help="the fit's --cache (default OUT/cache)")
    parser.add_argument("--account-only", action="store_true",
                        help="only sum the CPU time of the chunks of a finished fit")
    parser.add_argument("extra", nargs="*", help="more fit-cell options (after --)")
    args = parser.parse_args()
    cache = args.cache or args.out / "cache"
    if args.account_only:
        print(json.dumps(chunk_cpu_seconds(args.out, cache), indent=2))
        return
    if args.cache:
        args.extra = ["--cache", str(args.cache), *args.extra]
    results = {"machine_cores": os.cpu_count(), "workers": args.workers}
    for name in ("first", "rerun"):
        r = run(args.out, args.workers, args.extra)
        results[name] = r
        print(f"{name}: {r['seconds']:.1f} s wall, {r['cpu_s']:.1f} s cpu, load "
              f"{r['load_before']:.2f} -> {r['load_after']:.2f}, evaluations {r['evaluations']}, "
              f"{r['fit_trials']} fit trials + {r['confirmation_trials']} check trials",
              flush=True)
    print(results["first"]["report"])
    results["chunks"] = chunk_cpu_seconds(args.out, cache)
    print(json.dumps(results["chunks"]))
    (args.out / "bench.json").write_text(json.dumps(results, indent=2) + "\n")


if __name__ == "__main__":
    main()
