"""FEM robustness benchmark: the calibration's contact experiments over disk diameters.

For every disk diameter (default 10 to 46 mm every 0.5 mm, eight random values in the
same range and a diameter that once failed) runs ``disk-plates``, ``disk-disk`` and
``disk-wall`` of :func:`multiscale.fem.calibrate.calibrate` (the default ring's walls
and hinge, 12 forces from 1 to 50 N; the hinge and wall experiments do not depend on
the diameter) and prints one line per diameter: the time, the Newton iterations of
each experiment (with the load steps that held a cycling contact pairing,
:mod:`multiscale.fem.solver`) and any failure. Ends with the number of failures and the total time.

    PYTHONPATH=. .venv/bin/python benchmarks/bench_fem_sweep.py [--step 0.5] [--mesh-dir DIR]
"""

from __future__ import annotations

import argparse
import tempfile
import time

import numpy as np

from multiscale.errors import ConvergenceError, ParameterError
from multiscale.fem.calibrate import CalibrationConfig
from multiscale.fem.experiments import CASES, contact_curve
from multiscale.geometry import Ring

#: A diameter (mm) whose calibration failed (disk-disk at 50 N) before a cycling contact
#: pairing was held; the grid's 10, 17.5, 36.5 and 44.5 mm and the random 31.84 mm did too.
ONCE_FAILED = (40.342109382083095,)


def diameters(step: float, n_random: int, seed: int = 0) -> np.ndarray:
    grid = np.arange(10.0, 46.0 + 1e-9, step)
    extra = np.random.default_rng(seed).uniform(10.0, 46.0, n_random)
    return np.concatenate([grid, extra, ONCE_FAILED])


def run(diameter_mm: float, mesh_dir) -> tuple[float, dict]:
    """Seconds and, per experiment, the Newton iterations (and held pairings) or the error."""
    config = CalibrationConfig.for_ring(Ring(), diameter_mm)
    outcome = {}
    start = time.perf_counter()
    for case in CASES:
        try:
            curve = contact_curve(config.setup(case), config.forces_n, mesh_dir=mesh_dir,
                                  keep_fields=False)
            held = curve.timings.held_pairings
            outcome[case] = f"{int(curve.newton_iterations.sum())}" + (f" ({held} held)"
                                                                       if held else "")
        except (ConvergenceError, ParameterError) as error:
            outcome[case] = error
    return time.perf_counter() - start, outcome


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--step", type=float, default=0.5, help="grid step, mm")
    parser.add_argument("--random", type=int, default=8, help="random diameters")
    parser.add_argument("--mesh-dir", default=None, help="mesh cache (default: a temporary one)")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as scratch:
        mesh_dir = args.mesh_dir or scratch
        failures, total, times = [], 0.0, []
        for diameter in diameters(args.step, args.random):
            seconds, outcome = run(float(diameter), mesh_dir)
            total += seconds
            times.append(seconds)
            failed = {c: v for c, v in outcome.items() if isinstance(v, Exception)}
            cells = "  ".join(f"{c} {'FAIL' if c in failed else v}" for c, v in outcome.items())
            print(f"D = {diameter:8.4f} mm  {seconds:5.2f} s  iterations: {cells}", flush=True)
            for case, error in failed.items():
                print(f"    {case}: {type(error).__name__}: {error}", flush=True)
                failures.append((float(diameter), case))
    print(f"{len(times)} diameters, {len(failures)} failed experiments, total {total:.1f} s "
          f"(median {np.median(times):.2f} s, max {max(times):.2f} s per diameter)")
    for diameter, case in failures:
        print(f"  failed: D = {diameter!r} mm, {case}")


if __name__ == "__main__":
    main()
