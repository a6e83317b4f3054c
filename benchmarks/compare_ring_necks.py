"""The ring with one disk per cell (or none): B of the FEM (the sector, linear elasticity)
against the ring DEM with its hinges at the nodes and at their printed necks
(``multiscale.fem.ring.compare_ring``; docs/fem_ring.md), under a pressure on the outer
face or a cord round the ring. About a minute per load and diameter on 2 cores.

    python benchmarks/compare_ring_necks.py [--load pressure cord] [--diameter 45 0]
"""

import argparse
import time

import numpy as np

from multiscale.fem.ring import (
    RingSetup,
    build_ring,
    compare_ring,
    dem_ring_ramp,
    ring_pressure_ramp,
)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--load", nargs="+", default=["pressure"], choices=["pressure", "cord"])
    parser.add_argument("--diameter", type=float, nargs="+", default=[45.0])
    args = parser.parse_args()
    pressures = np.linspace(0.0035, 0.07, 20)
    for load in args.load:
        for diameter in args.diameter:
            start = time.perf_counter()
            fem = ring_pressure_ramp(build_ring(RingSetup(diameter_mm=diameter)), pressures,
                                     load=load, keep_fields=False)
            print(f"{load}, {diameter:g} mm disks: FEM sector {time.perf_counter() - start:.1f} s")
            for neck in (False, True):
                start = time.perf_counter()
                comparison = compare_ring(fem, dem_ring_ramp(diameter, pressures,
                                                             hinge_at_neck=neck, load=load))
                print(f"DEM, hinges {'at the necks' if neck else 'at the nodes'}: "
                      f"{time.perf_counter() - start:.1f} s")
                print("  P (MPa)  B FEM  B DEM  DEM/FEM")
                for p, b_fem, b_dem, ratio in zip(comparison.pressure_mpa, comparison.fem_b_mpa,
                                                  comparison.dem_b_mpa, comparison.ratio,
                                                  strict=True):
                    if np.isfinite(ratio):
                        print(f"  {p:7.4f} {b_fem:6.2f} {b_dem:6.2f} {ratio:7.3f}")


if __name__ == "__main__":
    main()
