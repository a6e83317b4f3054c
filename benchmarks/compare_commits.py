"""Run one benchmark for two git revisions side by side and print the ratio.

Each revision is checked out in a worktree of its own (detached, under
``--workdir``), warmed up once (numba compiles into that worktree's cache), then
the two are run in turn, old then new, ``--repeat`` times, so that a drift of
the machine's load falls on both alike. Each run is the revision's own copy of
the benchmark script (the current one where the revision has none, or with
``--same-script``), with its package first on ``PYTHONPATH`` (worker processes
inherit it).

A figure is either the run's wall-clock time (default) or every number that a
regular expression with one group captures in the benchmark's output
(``--metric``), one figure per match. Prints the median of each figure for
each revision and the ratio new / old, and the same for the smallest value. On a
shared machine prefer the CPU-time figures that the benchmarks print.

    python benchmarks/compare_commits.py 8ccc04c HEAD --same-script \\
        --metric "([0-9.]+) trials per cpu-s" -- \\
        benchmarks/bench_enumerate.py --trials 5000 --particles 7 --workers 1
    python benchmarks/compare_commits.py 8ccc04c HEAD --same-script \\
        --metric "cpu ([0-9.]+) us per step" -- benchmarks/bench_ring.py --scaling-only
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def resolve(revision: str) -> str:
    """The full commit hash of ``revision`` in this repository."""
    cmd = ["git", "-C", str(ROOT), "rev-parse", "--verify", f"{revision}^{{commit}}"]
    return subprocess.run(cmd, check=True, capture_output=True, text=True).stdout.strip()


def checkout(commit: str, workdir: Path) -> Path:
    """A detached worktree of ``commit`` under ``workdir`` (reused if it is there)."""
    path = workdir / commit[:12]
    if not (path / ".git").exists():
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", "--force",
                        str(path), commit], check=True, capture_output=True)
    return path


def run(tree: Path, script: str, args: list[str], metric: re.Pattern | None,
        same_script: bool = False) -> list[float]:
    """One run of ``script`` in ``tree``: its figures."""
    own = tree / script
    path = own if own.exists() and not same_script else (ROOT / script)
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [str(tree)] + [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p]))
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, str(path), *args], cwd=tree, env=env,
                          capture_output=True, text=True)
    seconds = time.perf_counter() - t0
    if proc.returncode != 0:
        raise SystemExit(f"{script} failed in {tree} (status {proc.returncode}):\n"
                         f"{proc.stderr[-2000:]}")
    if metric is None:
        return [seconds]
    values = [float(m) for m in metric.findall(proc.stdout)]
    if not values:
        raise SystemExit(f"--metric {metric.pattern!r} matched nothing in the output of "
                         f"{script}:\n{proc.stdout[-2000:]}")
    return values


def main(argv: list[str] | None = None) -> None:
    argv = sys.argv[1:] if argv is None else argv
    split = argv.index("--") if "--" in argv else len(argv)
    argv, bench = argv[:split], argv[split + 1:]
    parser = argparse.ArgumentParser(
        description=__doc__.splitlines()[0],
        usage="%(prog)s OLD NEW [--repeat N] [--metric REGEX] [--same-script] [--workdir DIR] "
              "-- SCRIPT [ARGS]")
    parser.add_argument("old", help="the reference revision (e.g. a commit or a branch)")
    parser.add_argument("new", help="the revision to compare with it")
    parser.add_argument("--repeat", type=int, default=3, help="runs of each revision")
    parser.add_argument("--metric", default=None,
                        help="regular expression with one group: the figures to compare "
                             "(default: wall-clock seconds of the run)")
    parser.add_argument("--same-script", action="store_true",
                        help="run this checkout's copy of the benchmark for both revisions")
    parser.add_argument("--workdir", default=None,
                        help="where the worktrees go (kept, and reused next time); "
                             "default a temporary folder, removed at the end")
    args = parser.parse_args(argv)
    if not bench:
        parser.error("give the benchmark after --, e.g. -- benchmarks/bench_ring.py")
    if args.repeat < 1:
        parser.error(f"--repeat must be >= 1, got {args.repeat}")
    metric = re.compile(args.metric) if args.metric else None
    script, script_args = bench[0], bench[1:]
    workdir = Path(args.workdir) if args.workdir else Path(tempfile.mkdtemp(prefix="bench-"))
    workdir.mkdir(parents=True, exist_ok=True)
    commits = {"old": resolve(args.old), "new": resolve(args.new)}
    trees = {k: checkout(c, workdir) for k, c in commits.items()}
    try:
        for key in ("old", "new"):  # compile into each worktree's numba cache
            print(f"warm-up {key} ({commits[key][:10]})", flush=True)
            run(trees[key], script, script_args, metric, args.same_script)
        figures: dict[str, list[list[float]]] = {"old": [], "new": []}
        for i in range(args.repeat):
            for key in ("old", "new"):
                values = run(trees[key], script, script_args, metric, args.same_script)
                figures[key].append(values)
                print(f"run {i + 1} {key}: " + ", ".join(f"{v:.6g}" for v in values), flush=True)
        n = min(len(v) for runs in figures.values() for v in runs)
        label = "seconds" if metric is None else metric.pattern
        print(f"median of {args.repeat} runs, {script} {' '.join(script_args)}")
        for j in range(n):
            old = statistics.median(v[j] for v in figures["old"])
            new = statistics.median(v[j] for v in figures["new"])
            best_old = min(v[j] for v in figures["old"])
            best_new = min(v[j] for v in figures["new"])
            print(f"  figure {j + 1} ({label}): old {old:.6g}  new {new:.6g}  "
                  f"new/old {new / old:.4f}   (smallest: old {best_old:.6g}  "
                  f"new {best_new:.6g}  new/old {best_new / best_old:.4f})")
    finally:
        if not args.workdir:
            for tree in trees.values():
                subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force",
                                str(tree)], capture_output=True)
            shutil.rmtree(workdir, ignore_errors=True)


if __name__ == "__main__":
    main()
