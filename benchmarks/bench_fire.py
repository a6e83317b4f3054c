"""Speed of the compiled FIRE relaxation: disks in one cell of the default ring.

Prints one line per case: disks, FIRE steps per second, microseconds per step
(wall clock) and CPU microseconds per step (steadier on a shared machine).
Run: python benchmarks/bench_fire.py
"""

from __future__ import annotations

import time

import numpy as np

from multiscale.dem import FireParams, Potential, Walls, relax_disks
from multiscale.geometry import Ring


def main() -> None:
    cell = Ring().cell
    walls = Walls.of_cell(cell)
    rng = np.random.default_rng(0)
    pot = Potential()
    relax_disks([[cell.free_region.centroid[0], cell.free_region.centroid[1]]], [1.0], walls,
                pot)  # compile or load the cache
    for n in (1, 6, 7, 25):
        # disks of a size that makes them overlap, so the relaxation has work to do
        radius = np.sqrt(0.8 * cell.free_area / (np.pi * n))
        steps, seconds, cpu = 0, 0.0, 0.0
        for _ in range(20):
            pos = cell.free_region.centroid + rng.normal(0, 5.0, (n, 2))
            t0, c0 = time.perf_counter(), time.process_time()
            res = relax_disks(pos, np.full(n, radius), walls, pot, FireParams(),
                              force_tolerance=1e-12, max_steps=200_000)
            seconds += time.perf_counter() - t0
            cpu += time.process_time() - c0
            steps += res.n_steps
        print(f"N={n:3d}  {steps / seconds:12.0f} FIRE steps/s  {1e6 * seconds / steps:8.3f} "
              f"us/step  cpu {1e6 * cpu / steps:8.3f} us/step")


if __name__ == "__main__":
    main()
