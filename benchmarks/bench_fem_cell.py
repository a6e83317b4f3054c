"""Speed of the one-cell FEM (multiscale.fem.cell): mesh, model, the Newton matrix and
the 20-step pressure ramp.

For the 7-disk packing (studies/packings/N7 entry 0): the unknowns, the time to mesh
and build the model, one assembly (elastic + contacts, the contact search apart) and
one factorisation of the whole tangent with each of the SuperLU orderings of
:data:`multiscale.fem.solver.LINEAR_SOLVERS`; then the 20-step pressure ramp to 0.07
MPa with the cell's condensed method (``--method damped``: the damped Newton iteration
it replaced): iterations per step, factorisations, right-hand sides, the time split
(assembly with the contact search, factorisation and solves with the flexibility
columns, the small contact problems) and the peak memory (the process's maximum resident
size before and after the ramp; tracemalloc is left out: it made the ramp 50 % slower).

``--friction MU``: Coulomb friction mu on every contact (``CellSetup(friction=mu)``;
the condensed method's Tresca-to-Coulomb fixed point, :mod:`multiscale.fem._condensed_friction`):
the fixed-point iterations are reported too.

    python benchmarks/bench_fem_cell.py [--coarse] [--method condensed|damped] [--no-ramp]
                                        [--friction MU]
"""

import argparse
import resource
import time

import numpy as np
import scipy.sparse.linalg as spla

from multiscale.dem.packing import read_packings, shipped_packings
from multiscale.errors import ConvergenceError
from multiscale.fem.cell import CELL_OPTIONS, CellSetup, build_cell, pressure_ramp
from multiscale.fem.solver import LINEAR_SOLVERS, NewtonOptions

#: The damped Newton (Levenberg-Marquardt) iteration the cell used before the condensed
#: method, for comparison.
LM_OPTIONS = NewtonOptions(damping=1e-8, max_iterations=150, max_gap_change_mm=0.5)

COARSE = {"contact_size_mm": 0.1, "size_mm": 2.0, "wall_size_mm": 1.0, "hinge_size_mm": 0.2}


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--coarse", action="store_true")
    parser.add_argument("--no-ramp", action="store_true")
    parser.add_argument("--method", choices=("condensed", "damped"), default="condensed")
    parser.add_argument("--friction", type=float, default=0.0, metavar="MU")
    args = parser.parse_args()
    packing = read_packings(shipped_packings()["N7"])[0]
    kwargs = COARSE if args.coarse else {}
    start = time.perf_counter()
    cell = build_cell(CellSetup(packing.positions_mm, 2 * packing.radii_mm,
                                friction=args.friction, **kwargs))
    print(f"mesh + model: {time.perf_counter() - start:.2f} s, {cell.model.mesh.nvertices} "
          f"nodes, {len(cell.contacts)} contacts")
    model = cell.model
    fixed = np.concatenate([model.node_dofs(cell.hubs[i]) for i in cell.corner_hubs])
    free = np.setdiff1d(np.arange(model.n_dofs), fixed)
    print(f"unknowns: {len(free)}")
    u = np.zeros(model.n_dofs)
    start = time.perf_counter()
    _, stiffness = model.internal(u)
    elastic = time.perf_counter() - start
    start = time.perf_counter()
    states = model.contact_states(u)
    search = time.perf_counter() - start
    start = time.perf_counter()
    for state in states:
        stiffness = stiffness + state.tangent()
    matrix = stiffness[free][:, free].tocsc()
    contacts = time.perf_counter() - start
    print(f"assembly: elastic {1e3 * elastic:.1f} ms, contact search {1e3 * search:.1f} ms, "
          f"contact tangent + slicing {1e3 * contacts:.1f} ms")
    rhs = np.ones(len(free))
    for name, order in LINEAR_SOLVERS.items():
        times = []
        for _ in range(3):
            start = time.perf_counter()
            lu = spla.splu(matrix, permc_spec=order, diag_pivot_thresh=0.0,
                           options={"SymmetricMode": True})
            lu.solve(rhs)
            times.append(time.perf_counter() - start)
        print(f"factorisation + solve, {name:16s}: {1e3 * min(times):7.1f} ms, "
              f"fill {lu.L.nnz + lu.U.nnz:,}")
    start = time.perf_counter()
    spla.spsolve(matrix, rhs)
    print(f"scipy spsolve (SuperLU, COLAMD, partial pivoting): "
          f"{1e3 * (time.perf_counter() - start):.1f} ms")
    if args.no_ramp:
        return
    options = CELL_OPTIONS if args.method == "condensed" else LM_OPTIONS
    rss_before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 2**10
    start = time.perf_counter()
    try:
        curve = pressure_ramp(cell, np.linspace(0.0035, 0.07, 20), options=options,
                              keep_fields=False)
    except ConvergenceError as exc:
        print(f"20-step ramp: not converged after {time.perf_counter() - start:.1f} s: {exc}")
        return
    elapsed = time.perf_counter() - start
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 2**10
    t = curve.timings
    print(f"20-step ramp ({args.method}, mu = {args.friction:g}): {elapsed:.1f} s; "
          f"{curve.n_unknowns} unknowns; iterations per step "
          f"{curve.newton_iterations.tolist()} (total {int(curve.newton_iterations.sum())})")
    if args.friction > 0.0:
        print(f"  Tresca-to-Coulomb fixed-point iterations: {t.fixed_point_iterations} "
              f"({t.fixed_point_iterations / max(t.iterations, 1):.1f} per outer iteration)")
    print(f"  assembly {t.assembly:.2f} s (contact search {t.contact_search:.2f} s); "
          f"factorisation and solves {t.factorisation:.2f} s (flexibility columns "
          f"{t.condensation:.2f} s); small contact problems {t.contact_problem:.2f} s")
    print(f"  {t.factorisations} factorisations, {t.solves} right-hand sides, "
          f"{t.held_pairings} held pairings; the process's maximum resident size "
          f"{rss_before:.0f} MiB before the ramp, {rss:.0f} MiB after")
    print(f"  inward displacement at 0.07 MPa {curve.inward_displacement_mm[-1]:.6g} mm, "
          f"area strain {curve.area_strain[-1]:.6g}")


if __name__ == "__main__":
    main()
