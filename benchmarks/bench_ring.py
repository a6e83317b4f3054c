"""Benchmark of the ring DEM (issue 6).

1. The 7-particle ring (112 disks, 64 nodes): a 50-step cord ramp (loading) and
   shear ramps (12 loading steps) at 5 pressures; wall-clock seconds.
2. Scaling with the number of cells (16, 64, 256): time of one force evaluation
   and of one compiled FIRE step (5000 steps timed) of a ring with one disk per
   cell (0.98 of the largest disk that fits its cell), under 0.01 MPa (wall clock,
   and CPU time, which is steadier on a shared machine).

Run: ``.venv/bin/python benchmarks/bench_ring.py [PACKINGS.json:K]``.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

from multiscale.errors import MultiscaleError
from multiscale.geometry import Ring
from multiscale.ring.loads import (
    Load,
    ShearSetup,
    bulk_loads,
    kernel_load,
    quasi_static,
    shear_loads,
)
from multiscale.ring.model import RingModel

ROOT = Path(__file__).resolve().parents[1]


def seven_particle(spec: str) -> dict:
    model = RingModel.build(Ring(), spec)
    model.relax(model.initial_state())  # compile
    t0 = time.perf_counter()
    ring = model.ring
    bulk = quasi_static(model, bulk_loads(0.07 * ring.outer_radius * ring.height, 50,
                                          unload=False, kind="cord"))
    t_bulk = time.perf_counter() - t0
    t1 = time.perf_counter()
    p_eq = bulk.column("pressure_equivalent_mpa")
    for p in (0.01, 0.02, 0.03, 0.045, 0.06):
        i = int(np.argmin(np.abs(p_eq - p)))
        start = model.relax(bulk.states[i], kernel_load(model, Load(pressure_mpa=p))).x
        setup = ShearSetup.at(model, start)
        quasi_static(model, shear_loads(p, 12.0, 12, unload=False), start, shear=setup,
                     kind="shear")
    t_shear = time.perf_counter() - t1
    return {"disks": model.n_disks, "nodes": model.n_nodes, "bulk_s": t_bulk,
            "shear_s": t_shear, "total_s": t_bulk + t_shear}


def scaling(n_cells: int) -> dict:
    ring = Ring(n_cells=n_cells, inner_radius=102.46 * n_cells / 16,
                outer_radius=102.46 * n_cells / 16 + 45.35)
    model = RingModel.build(ring, f"disk:{0.98 * ring.largest_disk_diameter}")
    x = model.initial_state()
    kl = kernel_load(model, Load(pressure_mpa=0.01))
    model.energy_and_forces(x, kl)
    t0 = time.perf_counter()
    for _ in range(2000):
        model.energy_and_forces(x, kl)
    t_eval = (time.perf_counter() - t0) / 2000
    try:  # load the compiled loop (numba's cache) before timing it
        model.relax(x, kl, max_steps=1, chunk=1)
    except MultiscaleError:
        pass
    t1, c1 = time.perf_counter(), time.process_time()
    steps = 0
    try:
        steps = model.relax(x, kl, max_steps=5000, chunk=5000).n_steps
    except MultiscaleError as exc:  # a step limit is expected: we time 5000 steps
        steps = 5000 if "step limit" in str(exc) else 0
    per_step = (time.perf_counter() - t1) / max(steps, 1)
    cpu_per_step = (time.process_time() - c1) / max(steps, 1)
    return {"cells": n_cells, "eval_us": 1e6 * t_eval, "step_us": 1e6 * per_step,
            "step_cpu_us": 1e6 * cpu_per_step, "fire_steps": steps}


def main(argv):
    spec = str(ROOT / "multiscale/data/packings/N7/packings.json:0")
    if len(argv) > 1 and not argv[1].startswith("--"):
        spec = argv[1]
    if not Path(spec.rpartition(":")[0] or spec).exists():
        spec = str(ROOT / "tests/dem/data/n7_packing.json:0")
    r = seven_particle(spec) if "--scaling-only" not in argv else None
    if r:
        print(f"7-particle ring ({r['disks']} disks, {r['nodes']} nodes): 50-step bulk ramp "
              f"{r['bulk_s']:.1f} s, shear at 5 pressures {r['shear_s']:.1f} s, "
              f"total {r['total_s']:.1f} s (target < 60 s)")
    for n in (16, 64, 256):
        s = scaling(n)
        print(f"{s['cells']:>4} cells: force evaluation {s['eval_us']:.1f} us, FIRE step "
              f"{s['step_us']:.1f} us ({s['step_us'] / s['cells']:.2f} us per cell, "
              f"{s['fire_steps']} steps timed; cpu {s['step_cpu_us']:.1f} us per step)")


if __name__ == "__main__":
    main(sys.argv)
