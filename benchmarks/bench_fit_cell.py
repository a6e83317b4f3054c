"""Wall time of the whole ``multiscale fit-cell`` (the issue's target: under 30 min on 2 cores).

Runs the command as a user does (start-up, worker processes, cache writes, the check
enumeration of the best shape and its galleries included) into ``--out``, then runs it
again on the same directory to time the cached rerun. Prints one line per run: wall
seconds, CPU seconds of the whole process tree (steadier than the wall clock on a
shared machine), the load average before and after, and the number of evaluations
and trials from ``OUT/fit.json``.

    python benchmarks/bench_fit_cell.py --out studies/results/fit_cell [--workers 2]
        [-- extra fit-cell options]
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


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, required=True)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("extra", nargs="*", help="more fit-cell options (after --)")
    args = parser.parse_args()
    results = {"machine_cores": os.cpu_count(), "workers": args.workers}
    for name in ("first", "rerun"):
        r = run(args.out, args.workers, args.extra)
        results[name] = r
        print(f"{name}: {r['seconds']:.1f} s wall, {r['cpu_s']:.1f} s cpu, load "
              f"{r['load_before']:.2f} -> {r['load_after']:.2f}, evaluations {r['evaluations']}, "
              f"{r['fit_trials']} fit trials + {r['confirmation_trials']} check trials",
              flush=True)
    print(results["first"]["report"])
    (args.out / "bench.json").write_text(json.dumps(results, indent=2) + "\n")


if __name__ == "__main__":
    main()
