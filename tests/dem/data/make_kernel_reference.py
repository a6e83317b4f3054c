"""Write ``kernel_reference.json``: outputs of the compiled FIRE drivers, to compare bitwise.

The stored file was made at commit 8ccc04c (before the FIRE loops were merged into
one), from a checkout of that commit:

    PYTHONPATH=<checkout of 8ccc04c> python tests/dem/data/make_kernel_reference.py OUT.json

``tests/dem/test_kernel_reference.py`` recomputes every case with the code under test
and compares with ``==``. Rerun this script only on purpose: a new file means new
numbers, and the test then no longer shows that the old ones are kept.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent


def jamming_cases() -> list[dict]:
    from multiscale.dem.jamming import JammingParams, jam, trial_seed
    from multiscale.geometry import Ring

    cell = Ring().cell
    cases = [("newton", 7, range(40), JammingParams()),
             ("hertz", 6, range(8), JammingParams(alpha=2.5)),
             ("plain", 3, range(4), JammingParams(use_newton=False))]
    out = []
    for name, n, trials, params in cases:
        for t in trials:
            r = jam(cell, n, seed=trial_seed(0, t), params=params, trial=t)
            out.append({"case": name, "n_disks": n, "trial": t, "reason": r.reason,
                        "positions_mm": r.positions_mm.tolist(), "radii_mm": r.radii_mm.tolist(),
                        "phi": r.phi, "pressure": r.pressure, "growth_steps": r.growth_steps,
                        "fire_steps": r.fire_steps, "newton_iterations": r.newton_iterations})
    return out


def relax_start(n: int, seed: int):
    """``n`` overlapping disks scattered about the centre of the default ring's cell."""
    from multiscale.geometry import Ring

    cell = Ring().cell
    rng = np.random.default_rng(seed)
    radius = np.sqrt(0.8 * cell.free_area / (np.pi * n))
    return cell.free_region.centroid + rng.normal(0, 5.0, (n, 2)), np.full(n, radius)


RELAX_CASES = [  # (disks, seed, alpha, max_steps)
    (7, 0, 2.0, 200_000), (6, 1, 2.5, 200_000), (7, 2, 2.0, 150)]


def relax_cases() -> list[dict]:
    from multiscale.dem import FireParams, Potential, Walls, contacts, relax_disks, virial_stress
    from multiscale.geometry import Ring

    cell = Ring().cell
    walls = Walls.of_cell(cell)
    out = []
    for n, seed, alpha, max_steps in RELAX_CASES:
        pos, radii = relax_start(n, seed)
        pot = Potential(eps_pp=1.5, eps_pb=0.7, alpha=alpha)
        r = relax_disks(pos, radii, walls, pot, FireParams(), force_tolerance=1e-12,
                        max_steps=max_steps)
        st = virial_stress(contacts(r.positions, radii, walls, pot), cell.free_area)
        out.append({"n_disks": n, "seed": seed, "alpha": alpha, "max_steps": max_steps,
                    "positions": r.positions.tolist(), "forces": r.forces.tolist(),
                    "energy": r.energy, "n_steps": r.n_steps, "max_force": r.max_force,
                    "reason": r.reason, "stress": st.tensor.tolist()})
    return out


def minimize_case() -> dict:
    """The Python driver on three disks in a triangle (tests/dem/test_fire.py's system)."""
    from multiscale.dem import (
        FireParams,
        Potential,
        Walls,
        energy_and_forces,
        minimize,
        natural_time_step,
    )
    from multiscale.geometry import Cell

    tri = Cell.from_vertices([[0, 0], [10, 0], [5, 5 * np.sqrt(3)]], wall_thickness=0.4)
    walls = Walls.of_cell(tri)
    radii = np.full(3, 2.0)
    start = tri.centerline.centroid + np.random.default_rng(1).normal(0.0, 0.5, (3, 2))
    pot = Potential(eps_pp=1.0, eps_pb=0.5, alpha=2.5)

    def ef(x):
        r = energy_and_forces(x, radii, walls, pot)
        return r.energy, r.disk_forces

    r = minimize(ef, start, FireParams(dt=0.1 * natural_time_step(radii, pot)),
                 force_tolerance=1e-11, max_steps=10_000)
    return {"positions": r.positions.tolist(), "energy": r.energy, "n_steps": r.n_steps,
            "max_force": r.max_force, "reason": r.reason}


RING_CASES = [  # (fill, load kind, value, chunk)
    ("disk:44", "pressure", 0.01, 100), ("n7", "cord", 400.0, 50_000), ("n7", "shear", 3.0, 20_000)]


def ring_model(fill: str):
    from multiscale.geometry import Ring
    from multiscale.ring.model import RingModel

    if fill == "n7":
        fill = f"{HERE / 'n7_packing.json'}:0"
    try:  # since the ring as built: the reference is the idealised ring of hinged bars
        from multiscale.ring.model import Stiffness
        from multiscale.ring.structure import AsBuilt
    except ImportError:  # the commit that wrote the reference (8ccc04c)
        return RingModel.build(Ring(), fill)
    return RingModel.build(Ring(), fill, Stiffness.default(), as_built=AsBuilt.ideal())


def ring_load(model, kind: str, value: float):
    from multiscale.ring.loads import Load, ShearSetup, kernel_load

    if kind == "pressure":
        return kernel_load(model, Load(pressure_mpa=value))
    if kind == "cord":
        return kernel_load(model, Load(cord_tension_n=value))
    try:  # the dead force of 8ccc04c (since the ring as built, an option)
        setup = ShearSetup.at(model, model.initial_state(), control="force")
    except TypeError:
        setup = ShearSetup.at(model, model.initial_state())
    return kernel_load(model, Load(pressure_mpa=0.005, shear_force_n=value), setup)


def ring_cases() -> list[dict]:
    out = []
    for fill, kind, value, chunk in RING_CASES:
        model = ring_model(fill)
        r = model.relax(model.initial_state(), ring_load(model, kind, value), chunk=chunk)
        out.append({"fill": fill, "kind": kind, "value": value, "chunk": chunk,
                    "x": r.x.tolist(), "energy_nmm": r.energy_nmm, "parts": r.parts.tolist(),
                    "n_steps": r.n_steps, "max_force_n": r.max_force_n})
    return out


def main(argv) -> None:
    out = Path(argv[1]) if len(argv) > 1 else HERE / "kernel_reference.json"
    data = {"made_at": "8ccc04c", "jamming": jamming_cases(), "relax": relax_cases(),
            "minimize": minimize_case(), "ring": ring_cases()}
    out.write_text(json.dumps(data) + "\n")


if __name__ == "__main__":
    main(sys.argv)
