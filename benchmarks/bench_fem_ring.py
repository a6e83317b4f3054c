"""The ring FEM with one disk per cell (issue 14): unknowns, Newton iterations per step and
the time of a 20-step ramp to 0.07 MPa, for the empty ring and 44, 44.5, 45 mm disks;
with ``--dem`` the ring DEM along the same pressures and B of both; with ``--full`` the
empty ring also as the whole tiled ring (the check of the sector's reduction).

    PYTHONPATH=. python benchmarks/bench_fem_ring.py [--dem] [--full] [--out DIR]

Lengths mm, pressures and moduli MPa.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from multiscale.fem.ring import (
    RingSetup,
    build_ring,
    compare_ring,
    dem_ring_ramp,
    hand_estimate,
    ring_pressure_ramp,
    write_ring,
)


def _fem(diameter, pressures, full=False, out=None):
    start = time.perf_counter()
    fem = build_ring(RingSetup(diameter_mm=diameter, full=full))
    built = time.perf_counter() - start
    start = time.perf_counter()
    curve = ring_pressure_ramp(fem, pressures, keep_fields=out is not None)
    ramp = time.perf_counter() - start
    if out is not None:
        write_ring(curve, out, f"ring_{'full_' if full else ''}{diameter:g}mm")
    return curve, {"diameter_mm": diameter, "full": full, "nodes": int(fem.model.mesh.nvertices),
                   "unknowns": int(fem.n_unknowns), "build_s": round(built, 2),
                   "ramp_s": round(ramp, 2),
                   "factorisations_per_step": curve.newton_iterations[1:].tolist(),
                   "max_reaction_n": float(np.max(np.abs(curve.reaction_n), initial=0.0)),
                   "symmetry_error": float(curve.symmetry_error.max())}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=20)
    parser.add_argument("--max-pressure", type=float, default=0.07)
    parser.add_argument("--diameters", type=float, nargs="+", default=[0.0, 44.0, 44.5, 45.0])
    parser.add_argument("--dem", action="store_true", help="also the ring DEM, and B of both")
    parser.add_argument("--full", action="store_true", help="also the whole empty ring")
    parser.add_argument("--out", type=Path, help="write CSV and VTU/PVD fields here")
    args = parser.parse_args(argv)
    pressures = np.linspace(0.0, args.max_pressure, args.steps + 1)[1:]
    report = []
    for diameter in args.diameters:
        curve, row = _fem(diameter, pressures, out=args.out)
        row["fem_B_mpa"] = curve.bulk_modulus().round(3).tolist()
        row["hand_B_mpa"] = {k: round(v, 2) for k, v in hand_estimate(
            diameter_mm=diameter).items()}
        if args.dem:
            start = time.perf_counter()
            dem = dem_ring_ramp(diameter, pressures)
            row["dem_s"] = round(time.perf_counter() - start, 1)
            comparison = compare_ring(curve, dem)
            row["dem_B_mpa"] = dem.bulk_modulus().round(3).tolist()
            row["dem_over_fem"] = comparison.ratio.round(3).tolist()
            row["unbuckled"] = comparison.unbuckled.tolist()
            row["within_10_percent"] = comparison.within
        report.append(row)
        print(json.dumps(row), flush=True)
    if args.full:
        _, row = _fem(0.0, pressures, full=True)
        report.append(row)
        print(json.dumps(row), flush=True)
    if args.out is not None:
        (args.out / "bench_fem_ring.json").write_text(json.dumps(report, indent=1))


if __name__ == "__main__":
    main()
