"""The one-cell DEM (multiscale.ring.cell) against the cell FEM (multiscale.fem.cell).

For the densest 7-disk packing (the shipped N7 entry 0) under a pressure on the outer
wall, the corner hubs held, at the given pressures: the outer wall's mean inward
displacement, the cell's area change and every contact's force, FEM against DEM, and
the empty cell's outer wall at 0.0035 MPa (the hand estimate of docs/fem.md). The FEM
on the coarse mesh of the tests unless ``--contact-size`` says otherwise.

    python benchmarks/compare_cell.py [--pressures 0.01 0.02] [--contact-size 0.1]

Prints a table (the one in docs/fem.md) and the FEM's time and factorisations.
"""

import argparse
import tempfile
import time

import numpy as np

from multiscale.dem.packing import read_packings, shipped_packings
from multiscale.fem.cell import CellSetup, build_cell
from multiscale.fem.cell import pressure_ramp as fem_ramp
from multiscale.ring.cell import one_cell
from multiscale.ring.cell import pressure_ramp as dem_ramp

COARSE = {"size_mm": 2.0, "wall_size_mm": 1.0, "hinge_size_mm": 0.2}


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--pressures", type=float, nargs="+", default=[0.01, 0.02])
    parser.add_argument("--contact-size", type=float, default=0.1)
    args = parser.parse_args()
    packing = read_packings(shipped_packings()["N7"])[0]
    centres, diameters = packing.positions_mm, 2.0 * packing.radii_mm
    start = time.perf_counter()
    cell = build_cell(CellSetup(centres, diameters, contact_size_mm=args.contact_size,
                                **COARSE), mesh_dir=tempfile.mkdtemp())
    fem = fem_ramp(cell, args.pressures, keep_fields=False)
    fem_s = time.perf_counter() - start
    start = time.perf_counter()
    dem = dem_ramp(one_cell(centres, diameters), args.pressures)
    dem_s = time.perf_counter() - start
    print(f"FEM: {fem.n_unknowns} unknowns, {fem_s:.1f} s, factorisations per step "
          f"{fem.newton_iterations.tolist()}; DEM: {dem_s:.2f} s, FIRE steps "
          f"{dem.fire_steps.tolist()}")
    header = " | ".join(f"P = {p:g} MPa FEM / DEM" for p in args.pressures)
    print(f"| | {header} |")
    print("|---|" + "---|" * len(args.pressures))

    def row(name, a, b, fmt):
        cells = " | ".join(f"{x:{fmt}} / {y:{fmt}}" for x, y in zip(a, b, strict=True))
        print(f"| {name} | {cells} |")

    row("outer wall's mean inward displacement, mm", fem.inward_displacement_mm,
        dem.inward_displacement_mm, ".4f")
    row("area change, mm^2 (FEM: inner faces; DEM: centre lines)",
        fem.cavity_area_mm2 - fem.reference_area_mm2, dem.area_change_mm2, ".3f")
    zero = np.zeros(len(args.pressures))
    for key in sorted(set(fem.contact_forces_n) | set(dem.contact_forces_n)):
        a, b = fem.contact_forces_n.get(key, zero), dem.contact_forces_n.get(key, zero)
        if max(np.abs(a).max(), np.abs(b).max()) > 1e-3:
            row(f"{key}, N", a, b, ".3f")
    empty = dem_ramp(one_cell(np.zeros((0, 2)), np.zeros(0)), [0.0035])
    print(f"empty cell, DEM, 0.0035 MPa: outer wall's mean inward displacement "
          f"{empty.inward_displacement_mm[0]:.4f} mm (FEM, disks held: 0.0189 mm)")


if __name__ == "__main__":
    main()
