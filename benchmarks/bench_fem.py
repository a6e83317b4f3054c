"""FEM benchmark: a disk-between-plates curve of 20 load steps (1 to 50 N).

Prints the wall-clock time (cold: gmsh included; warm: mesh from the cache),
the largest error of the contact half-width against Hertz, and the time of one
Newton iteration over the time of one assembly plus one sparse factorisation of
the same system. Targets (issue 4): under 20 s, within 2 %, ratio under 2.

    .venv/bin/python benchmarks/bench_fem.py
"""

from __future__ import annotations

import tempfile
import time

import numpy as np
import scipy.sparse.linalg as spla
from skfem import asm

from multiscale.fem.elasticity import linear_elasticity
from multiscale.fem.experiments import ContactSetup, _contact_model, _mesh, contact_curve

FORCES = np.geomspace(1.0, 50.0, 20)


def _assembly_and_factorisation(setup: ContactSetup, mesh_dir, repeats=5):
    fem_mesh = _mesh(setup, setup.contact_size(FORCES[0]), mesh_dir)
    model, plate, fixed, _ = _contact_model(setup, fem_mesh)
    u = np.zeros(model.n_dofs)
    u[plate] = 0.5 * 9.4e-3  # near the 50 N state: the contact rows are active
    free = np.setdiff1d(np.arange(model.n_dofs), fixed)
    t_asm, t_fact = [], []
    for _ in range(repeats):
        start = time.perf_counter()
        stiffness = asm(linear_elasticity(setup.particle), model.basis) * setup.thickness_mm
        t_asm.append(time.perf_counter() - start)
    del stiffness
    _, tangent = model.internal(u)
    for state in model.contact_states(u):
        tangent = tangent + state.tangent()
    matrix = tangent[free][:, free].tocsc()
    for _ in range(repeats):
        start = time.perf_counter()
        spla.splu(matrix, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
                  options={"SymmetricMode": True})
        t_fact.append(time.perf_counter() - start)
    return min(t_asm), min(t_fact), matrix.shape[0]


def main() -> None:
    setup = ContactSetup(case="disk-plates")
    with tempfile.TemporaryDirectory() as cold_dir:
        start = time.perf_counter()
        curve = contact_curve(setup, FORCES, mesh_dir=cold_dir, keep_fields=False)
        cold = time.perf_counter() - start
        start = time.perf_counter()
        curve = contact_curve(setup, FORCES, mesh_dir=cold_dir, keep_fields=False)
        warm = time.perf_counter() - start
        t_asm, t_fact, n_free = _assembly_and_factorisation(setup, cold_dir)
    error = np.abs(curve.half_width_mm / curve.hertz_half_width_mm - 1.0)
    peak = np.abs(curve.peak_pressure_mpa / curve.hertz_peak_pressure_mpa - 1.0)
    timings = curve.timings
    per_iteration = timings.total / timings.iterations
    print(f"disk between plates, D = {setup.diameter_mm:g} mm, {len(FORCES)} load steps "
          f"{FORCES[0]:g}-{FORCES[-1]:g} N, {curve.n_nodes} nodes, {n_free} free dofs")
    print(f"time, mesh made by gmsh:  {cold:.2f} s")
    print(f"time, mesh from cache:    {warm:.2f} s  ({timings.iterations} Newton iterations)")
    print(f"half-width vs Hertz:      max error {100 * error.max():.2f} % "
          f"(RMS {100 * np.sqrt(np.mean(error**2)):.2f} %)")
    print(f"peak pressure vs Hertz:   max error {100 * peak.max():.2f} %")
    print(f"one Newton iteration:     {1e3 * per_iteration:.2f} ms")
    print(f"one assembly + one LU:    {1e3 * t_asm:.2f} + {1e3 * t_fact:.2f} ms")
    print(f"ratio:                    {per_iteration / (t_asm + t_fact):.2f}")


if __name__ == "__main__":
    main()
