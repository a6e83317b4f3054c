"""The one-cell DEM (multiscale.ring.cell) against the cell FEM (multiscale.fem.cell).

For the densest 7-disk packing (the shipped N7 entry 0) under a pressure on the outer
wall, the corner hubs held, at the given pressures: the outer wall's mean inward
displacement, the cell's area change and every contact's force, FEM against DEM, and
the empty cell's outer wall at 0.0035 MPa (the hand estimate of docs/fem.md). The FEM
on the coarse mesh of the tests unless ``--contact-size`` says otherwise.

    python benchmarks/compare_cell.py [--pressures 0.01 0.02] [--contact-size 0.1]
                                      [--hinge-at-neck]

Prints a table (the one in docs/fem.md) and the FEM's time and Newton iterations.
"""

import argparse

import numpy as np

from multiscale.dem.packing import read_packings, shipped_packings
from multiscale.fem.validate import COARSE_MESH, validate_cell
from multiscale.ring.cell import one_cell, pressure_ramp


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--pressures", type=float, nargs="+", default=[0.01, 0.02])
    parser.add_argument("--contact-size", type=float, default=0.1)
    parser.add_argument("--hinge-at-neck", action="store_true",
                        help="the DEM's hinges at their printed necks (default: the nodes)")
    args = parser.parse_args()
    packing = read_packings(shipped_packings()["N7"])[0]
    result = validate_cell(packing.positions_mm, 2.0 * packing.radii_mm, args.pressures,
                           mesh={**COARSE_MESH, "contact_size_mm": args.contact_size},
                           hinge_at_neck=args.hinge_at_neck)
    print(f"FEM: {result.n_unknowns} unknowns, {result.fem_seconds:.1f} s, Newton iterations per "
          f"step {result.factorisations.tolist()}; DEM: {result.dem_seconds:.2f} s")
    header = " | ".join(f"P = {p:g} MPa FEM / DEM" for p in result.pressure_mpa)
    print(f"| | {header} |")
    print("|---|" + "---|" * len(result.pressure_mpa))

    def row(name, a, b, fmt):
        cells = " | ".join(f"{x:{fmt}} / {y:{fmt}}" for x, y in zip(a, b, strict=True))
        print(f"| {name} | {cells} |")

    row("outer wall's mean inward displacement, mm", result.fem_inward_mm,
        result.dem_inward_mm, ".4f")
    row("area change, mm^2 (FEM: inner faces; DEM: centre lines)",
        result.fem_area_change_mm2, result.dem_area_change_mm2, ".3f")
    for key in result.contacts:
        a, b = result.force("fem", key), result.force("dem", key)
        if max(np.abs(a).max(), np.abs(b).max()) > 1e-3:
            row(f"{key}, N", a, b, ".3f")
    empty = pressure_ramp(one_cell(np.zeros((0, 2)), np.zeros(0)), [0.0035])
    print(f"empty cell, DEM, 0.0035 MPa: outer wall's mean inward displacement "
          f"{empty.inward_displacement_mm[0]:.4f} mm (FEM, disks held: 0.0189 mm)")


if __name__ == "__main__":
    main()
