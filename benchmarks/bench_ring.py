"""Benchmark of the ring DEM as built (issue "the physical ring, part 1").

1. ``multiscale run``'s work: the default study (the 7-particle ring as built: beams,
   wall contact, the 0.3 mm imperfection, printed disks, FEM-calibrated power-law
   contacts; the cord ramp up and down with the stability check, displacement-driven
   shear at 5 pressures), wall-clock and CPU seconds, FIRE steps per load step.
2. One displacement-driven shear step of the 25-particle ring (400 disks) from a
   state under the cord (target < 2 s).
3. One force evaluation and one FIRE step of the 7-particle ring as built, against the
   idealised ring of hinged bars.

Run: ``.venv/bin/python benchmarks/bench_ring.py [--quick]``. Prints JSON.
"""

from __future__ import annotations

import json
import sys
import tempfile
import time

import numpy as np

from multiscale.geometry import Ring
from multiscale.ring import RingModel
from multiscale.ring.loads import Load, kernel_load
from multiscale.ring.ramp import shear_by_displacement
from multiscale.ring.structure import AsBuilt
from multiscale.studies.pipeline import run_study
from multiscale.studies.spec import default_study

N7 = "studies/packings/N7/packings.json:0"


def _clock():
    return time.perf_counter(), time.process_time()


def main_job(quick: bool) -> dict:
    spec = default_study(N7, quick=quick)
    with tempfile.TemporaryDirectory() as out:
        wall, cpu = _clock()
        result = run_study(spec, out, progress=False)
        wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    run = result.runs[0] if hasattr(result, "runs") else None
    out = {"quick": quick, "wall_s": wall, "cpu_s": cpu}
    if run is not None:
        steps = [s.fire_steps for r in (run.bulk, *run.shears) for s in r.steps]
        out.update(load_steps=len(steps), fire_steps_per_load_step=float(np.mean(steps)))
    return out


def shear_step_25() -> dict:
    ring = Ring()
    model = RingModel.build(ring, "random:25", seed=1000)  # the G/B study's seed
    load = Load(cord_tension_n=0.02 * ring.outer_radius * ring.height)
    x0 = model.relax(model.initial_state(), kernel_load(model, load)).x
    shear_by_displacement(model, x0, load, 1.0, 1, unload=False, max_displacement_mm=0.02)
    wall, cpu = _clock()
    ramp = shear_by_displacement(model, x0, load, 1.0, 1, unload=False,
                                 max_displacement_mm=0.05, first_step_mm=0.05)
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    steps = len(ramp.steps) - 1  # the u = 0 state is a relaxation too
    return {"disks": model.n_disks, "wall_nodes": model.n_nodes,
            "seconds_per_step": wall / (steps + 1), "cpu_per_step": cpu / (steps + 1),
            "fire_steps": [s.fire_steps for s in ramp.steps]}


def evaluation_cost() -> dict:
    ring = Ring()
    out = {}
    for name, built in (("as built", AsBuilt()), ("hinged bars", AsBuilt.ideal())):
        model = RingModel.build(ring, N7, as_built=built)
        x = model.initial_state()
        contacts = model.wall_contacts(x)
        model.energy_and_forces(x, contacts=contacts)
        n = 2000
        t = time.perf_counter()
        for _ in range(n):
            model.energy_and_forces(x, contacts=contacts)
        out[name] = {"points": model.n_nodes + model.n_disks,
                     "evaluation_us_with_python_overhead": (time.perf_counter() - t) / n * 1e6}
    return out


if __name__ == "__main__":
    quick = "--quick" in sys.argv
    report = {"evaluation": evaluation_cost(), "shear_step_25_particles": shear_step_25(),
              "main_job": main_job(quick)}
    print(json.dumps(report, indent=2))
