"""Benchmark of the ring DEM as built (issues "the physical ring", parts 1 and 2).

1. ``multiscale run`` itself (a subprocess, its 2 workers, friction on, the FEM
   calibration cached): the default study (the 7-particle ring as built, 2 realisations,
   a cord ramp up and down with the stability check, displacement-driven shear at 5
   pressures), wall-clock seconds (target < 5 min on 2 cores), FIRE steps per load step
   read back from its ramps; ``--frictionless``: the same with ``run --frictionless``.
2. One displacement-driven shear step of the 25-particle ring (400 disks) from a
   state under the cord (target < 2 s), frictionless and with friction.
3. One force evaluation and one FIRE step of the 7-particle ring as built, against the
   idealised ring of hinged bars, with and without friction.
4. ``--study``: the whole G/B study with its full ensembles
   (``multiscale study studies/g_over_b.toml``, 10 bulk and 5 shear realisations per
   configuration; target < 60 min on 2 cores), wall-clock seconds.

Run: ``.venv/bin/python benchmarks/bench_ring.py [--quick] [--study]``. Prints JSON.
"""

from __future__ import annotations

import json
import math
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from multiscale.geometry import Ring
from multiscale.ring import RingModel
from multiscale.ring._kernels import ring_fire
from multiscale.ring.friction import Friction
from multiscale.ring.loads import Load, kernel_load
from multiscale.ring.ramp import shear_by_displacement
from multiscale.ring.relax import fire_params
from multiscale.ring.structure import AsBuilt

N7 = "studies/packings/N7/packings.json:0"


def _clock():
    return time.perf_counter(), time.process_time()


def _cli(*args: str) -> tuple[float, Path]:
    """Wall-clock seconds of ``multiscale ARGS --out TMP`` (a fresh directory), and TMP."""
    out = Path(tempfile.mkdtemp(prefix="bench_ring_"))
    t = time.perf_counter()
    subprocess.run([sys.executable, "-m", "multiscale", *args, "--out", str(out)], check=True,
                   stdout=subprocess.DEVNULL)
    return time.perf_counter() - t, out


def _fire_steps(out: Path) -> dict:
    steps = [s["fire_steps"] for path in out.rglob("r*/*.json") if path.name != "table.json"
             for s in json.loads(path.read_text())["steps"]]
    return {"load_steps": len(steps), "fire_steps_per_load_step": float(np.mean(steps)),
            "largest_fire_steps": int(np.max(steps))}


def main_job(quick: bool, frictionless: bool = False) -> dict:
    args = ["run"] + (["--quick"] if quick else []) + (["--frictionless"] if frictionless else [])
    wall, out = _cli(*args)
    report = {"command": " ".join(["multiscale", *args]), "wall_s": wall, **_fire_steps(out)}
    shutil.rmtree(out)
    return report


def whole_study() -> dict:
    wall, out = _cli("study", "studies/g_over_b.toml")
    report = {"command": "multiscale study studies/g_over_b.toml", "wall_s": wall,
              **_fire_steps(out), "out": str(out)}
    return report


def shear_step_25(friction: Friction) -> dict:
    ring = Ring()
    # the G/B study's seed
    model = RingModel.build(ring, "random:25", seed=1000, friction=friction)
    load = Load(cord_tension_n=0.02 * ring.outer_radius * ring.height)
    start = model.relax(model.initial_state(), kernel_load(model, load))
    x0, history = start.x, start.history
    shear_by_displacement(model, x0, load, 1.0, 1, unload=False, max_displacement_mm=0.02,
                          history=history)
    wall, cpu = _clock()
    ramp = shear_by_displacement(model, x0, load, 1.0, 1, unload=False,
                                 max_displacement_mm=0.05, first_step_mm=0.05,
                                 history=history)
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    steps = len(ramp.steps) - 1  # the u = 0 state is a relaxation too
    return {"friction": friction.active, "disks": model.n_disks, "wall_nodes": model.n_nodes,
            "seconds_per_step": wall / (steps + 1), "cpu_per_step": cpu / (steps + 1),
            "fire_steps": [s.fire_steps for s in ramp.steps]}


def evaluation_cost() -> dict:
    """Microseconds per FIRE step (the compiled loop: one force evaluation and one update)
    of the 7-particle ring under a cord of 20 N, from its start."""
    ring = Ring()
    out = {}
    for name, built, friction in (("hinged bars", AsBuilt.ideal(), Friction.none()),
                                  ("as built", AsBuilt(), Friction.none()),
                                  ("as built, friction", AsBuilt(), Friction())):
        model = RingModel.build(ring, N7, as_built=built, friction=friction)
        x = model.initial_state()
        load = kernel_load(model, Load(cord_tension_n=20.0))
        system = model.system(load, model.wall_contacts(x), model.friction_history(x))
        fire = fire_params(model)
        scalars = fire.initial_scalars(fire.dt / math.sqrt(model.stiffest_rate()))
        n = 20_000
        v, f = np.zeros_like(x), np.zeros_like(x)
        ring_fire(system, x.copy(), v.copy(), f, scalars, fire.kernel_params(), 0.0, 10)
        t = time.perf_counter()
        run = ring_fire(system, x, v, f, scalars, fire.kernel_params(), 0.0, n)
        seconds = time.perf_counter() - t
        out[name] = {"rows": len(x), "fire_step_us": seconds / int(run[1]) * 1e6}
    return out


if __name__ == "__main__":
    quick = "--quick" in sys.argv
    report = {"fire_step": evaluation_cost(),
              "shear_step_25_particles": [shear_step_25(Friction.none()),
                                          shear_step_25(Friction())],
              "main_job": main_job(quick),
              "main_job_frictionless": main_job(quick, frictionless=True)}
    if "--study" in sys.argv:
        report["g_over_b_study"] = whole_study()
    print(json.dumps(report, indent=2))
