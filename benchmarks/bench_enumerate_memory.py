"""Memory of ``multiscale enumerate --trials 10^9`` in its first minute.

Trials are handed to the workers lazily, a bounded number of chunks in flight, so
the memory of the whole process tree must not depend on ``--trials`` (before the
streaming, 10^12 trials grew by ~250 MB/s before the first chunk was written).
Runs the command for ``--seconds`` (60), samples the resident memory of the
process tree every 0.1 s, then kills the main process with SIGKILL and checks
that its workers die with it. Prints the peak, the memory after the first and
the last tenth of the run (a growth between them would be a leak), the chunks
written and the workers left.

    python benchmarks/bench_enumerate_memory.py [--trials 1000000000] [--seconds 60]

The issue's target: under 1 GB.
"""

from __future__ import annotations

import argparse
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_enumerate import _tree_rss_kb  # noqa: E402 - the benchmarks' shared sampler

ROOT = Path(__file__).resolve().parents[1]


def _children(pid: int) -> list[int]:
    kids = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                text = (entry / "status").read_text()
            except OSError:
                continue
            fields = dict(line.split(":", 1) for line in text.splitlines() if ":" in line)
            if int(fields.get("PPid", "0")) == pid and "Z" not in fields.get("State", ""):
                kids.append(int(entry.name))
    return kids


def run(trials: int, seconds: float, particles: int, workers: int) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "e"
        cmd = [sys.executable, "-m", "multiscale", "enumerate", "--particles", str(particles),
               "--trials", str(trials), "--workers", str(workers), "--quiet", "--out", str(out)]
        proc = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.DEVNULL)
        samples = []
        workers_seen: set[int] = set()
        t0 = time.perf_counter()
        while time.perf_counter() - t0 < seconds and proc.poll() is None:
            samples.append((time.perf_counter() - t0, _tree_rss_kb(proc.pid)))
            workers_seen.update(_children(proc.pid))
            time.sleep(0.1)
        if proc.poll() is not None:
            raise SystemExit(f"enumerate ended early with status {proc.returncode}")
        chunks = len(list((out / "chunks").glob("chunk_*.json")))
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait()
        time.sleep(5.0)
        left = [pid for pid in workers_seen if Path(f"/proc/{pid}").exists()
                and "Z" not in Path(f"/proc/{pid}/status").read_text().split("State:")[1][:4]]
    tenth = max(1, len(samples) // 10)
    return {"peak_mb": max(kb for _, kb in samples) / 1024.0,
            "first_tenth_mb": max(kb for _, kb in samples[:tenth]) / 1024.0,
            "last_tenth_mb": max(kb for _, kb in samples[-tenth:]) / 1024.0,
            "seconds": samples[-1][0], "chunks": chunks, "workers": len(workers_seen),
            "workers_left": len(left)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=10**9)
    parser.add_argument("--seconds", type=float, default=60.0)
    parser.add_argument("--particles", type=int, default=7)
    parser.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    args = parser.parse_args()
    r = run(args.trials, args.seconds, args.particles, args.workers)
    print(f"enumerate --particles {args.particles} --trials {args.trials} --workers "
          f"{args.workers}: {r['seconds']:.0f} s, {r['chunks']} chunks written, peak memory "
          f"{r['peak_mb']:.0f} MB (first tenth {r['first_tenth_mb']:.0f} MB, last tenth "
          f"{r['last_tenth_mb']:.0f} MB); after SIGKILL {r['workers_left']} of {r['workers']} "
          "workers left", flush=True)


if __name__ == "__main__":
    main()
