"""Jammed packings per second and peak memory of ``multiscale enumerate``.

Runs the whole command (start-up, worker processes, writing included) for N = 6
and N = 7 disks in the default ring cell and prints one line per case:
trials, seconds, trials/s, valid packings/s, failures, unique packings, the
peak resident memory of the whole process tree (sampled every 0.1 s), and the
CPU time of the whole tree with trials per CPU second (steadier than the wall
clock on a shared machine).

    python benchmarks/bench_enumerate.py [--trials 20000] [--workers 2] [--particles 6 7]

The issue's target: 10^5 trials of N = 7 in under 10 minutes on 2 cores
(>= 170 packings/s for the whole command), memory under 1 GB.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path


def _tree_rss_kb(root: int) -> int:
    """Resident memory (kB) of a process and all its descendants."""
    children: dict[int, list[int]] = {}
    rss: dict[int, int] = {}
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            text = Path(f"/proc/{entry}/status").read_text()
        except OSError:
            continue
        fields = dict(line.split(":", 1) for line in text.splitlines() if ":" in line)
        pid, ppid = int(entry), int(fields.get("PPid", "0").strip())
        children.setdefault(ppid, []).append(pid)
        rss[pid] = int(fields.get("VmRSS", "0 kB").split()[0]) if "VmRSS" in fields else 0
    total, stack = 0, [root]
    while stack:
        pid = stack.pop()
        total += rss.get(pid, 0)
        stack.extend(children.get(pid, []))
    return total


def run_case(particles: int, trials: int, workers: int, seed: int) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        cmd = [sys.executable, "-m", "multiscale", "enumerate", "--particles", str(particles),
               "--trials", str(trials), "--workers", str(workers), "--seed", str(seed),
               "--no-progress", "--out", tmp]
        t0 = time.perf_counter()
        cpu0 = resource.getrusage(resource.RUSAGE_CHILDREN)
        proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL)
        peak = 0

        def sample():
            nonlocal peak
            while proc.poll() is None:
                peak = max(peak, _tree_rss_kb(proc.pid))
                time.sleep(0.1)

        thread = threading.Thread(target=sample, daemon=True)
        thread.start()
        proc.wait()
        seconds = time.perf_counter() - t0
        cpu1 = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpu = (cpu1.ru_utime + cpu1.ru_stime) - (cpu0.ru_utime + cpu0.ru_stime)
        thread.join()
        if proc.returncode != 0:
            raise SystemExit(f"enumerate failed with status {proc.returncode}")
        summary = json.loads((Path(tmp) / "summary.json").read_text())
    return {"particles": particles, "trials": trials, "workers": workers, "seconds": seconds,
            "trials_per_s": trials / seconds, "packings_per_s": summary["valid"] / seconds,
            "failed": summary["failed"], "failures": summary["failures_by_reason"],
            "unique": summary["unique"], "peak_rss_mb": peak / 1024.0, "cpu_s": cpu,
            "trials_per_cpu_s": trials / cpu}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=20_000)
    parser.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    parser.add_argument("--particles", type=int, nargs="+", default=[6, 7])
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    for n in args.particles:
        r = run_case(n, args.trials, args.workers, args.seed)
        print(f"N={r['particles']}  trials={r['trials']}  workers={r['workers']}  "
              f"{r['seconds']:.1f} s  {r['trials_per_s']:.1f} trials/s  "
              f"{r['packings_per_s']:.1f} packings/s  failed={r['failed']} {r['failures']}  "
              f"unique={r['unique']}  peak memory {r['peak_rss_mb']:.0f} MB  "
              f"cpu {r['cpu_s']:.1f} s  {r['trials_per_cpu_s']:.1f} trials per cpu-s", flush=True)


if __name__ == "__main__":
    main()
