"""The ring with one 45 mm disk per cell: B of the FEM (the sector, linear elasticity)
against the ring DEM with its hinges at the nodes and at their printed necks
(``multiscale.fem.ring.compare_ring``; docs/fem_ring.md). About a minute on 2 cores.

    python benchmarks/compare_ring_necks.py
"""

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
    pressures = np.linspace(0.0035, 0.07, 20)
    start = time.perf_counter()
    fem = ring_pressure_ramp(build_ring(RingSetup(diameter_mm=45.0)), pressures)
    print(f"FEM sector: {time.perf_counter() - start:.1f} s")
    for neck in (False, True):
        start = time.perf_counter()
        comparison = compare_ring(fem, dem_ring_ramp(45.0, pressures, hinge_at_neck=neck))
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
