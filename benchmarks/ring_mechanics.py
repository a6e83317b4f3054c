"""What the frictionless ring as built gives, beside its hand estimates (README table).

Secant B/E from 0 to 0.01 and 0.05 MPa of the ring as built (beams, wall contact, the
0.3 mm imperfection, printed disks, FEM-calibrated power-law contacts), under the cord
and under hydrostatic pressure, for the empty ring, the 7-particle ring (also with free
hinges, softer particles and thicker hinge necks) and the 45 mm single-disk ring; the
disk-wall contacts per state; the hand estimates of :mod:`multiscale.ring.estimates`.
About 5 minutes on one core (the FEM calibrations are cached).

Run: ``.venv/bin/python benchmarks/ring_mechanics.py``. Prints one JSON line per case.
"""

from __future__ import annotations

import json

from multiscale.errors import MultiscaleError
from multiscale.geometry import Ring
from multiscale.ring import RingModel
from multiscale.ring.calibrated import StiffnessChoice
from multiscale.ring.estimates import hand_estimates
from multiscale.ring.loads import Load
from multiscale.ring.ramp import quasi_static

N7 = "studies/packings/N7/packings.json:0"
PRESSURES_MPA = (0.01, 0.05)
CASES = (
    ("empty", {}, {}),
    (N7, {}, {}),
    (N7, {"overrides": (("k_theta_nmm_per_rad", 0.0),)}, {}),
    (N7, {"particle_youngs_modulus_mpa": 1750.0}, {}),
    (N7, {}, {"hinge_thickness": 0.9}),
    ("disk:45", {}, {}),
)


def secants(model: RingModel, kind: str) -> dict:
    ring = model.ring
    scale = ring.outer_radius * ring.height
    loads = [Load(cord_tension_n=p * scale) if kind == "cord" else Load(pressure_mpa=p)
             for p in (0.0, *PRESSURES_MPA)]
    ramp = quasi_static(model, loads)
    a, p = ramp.column("cavity_area_mm2"), ramp.column("pressure_equivalent_mpa")
    strain = (a[0] - a) / a[0]
    e = model.stiffness.youngs_modulus_mpa
    return {"B_over_E": [float(p[i] / strain[i] / e) for i in (1, 2)],
            "area_strain": [float(s) for s in strain[1:]],
            "disk_wall_contacts": [int(s.n_pw) for s in ramp.steps[1:]]}


def main() -> None:
    for fill, choice, ring_values in CASES:
        model = RingModel.build(Ring(**ring_values), fill, StiffnessChoice(**choice))
        est = hand_estimates(model.ring, model.stiffness, model.radii_mm, model.disk_cells)
        e = model.stiffness.youngs_modulus_mpa
        row = {"fill": fill, "choice": repr(choice), "ring": ring_values,
               "k_theta": model.stiffness.k_theta_nmm_per_rad,
               "estimate_B_over_E": est.ring_estimate / e,
               "hoop_outer_over_E": est.hoop_outer / e, "hoop_both_over_E": est.hoop_both / e,
               "shear_estimate_over_E": est.shear_estimate / e}
        for kind in ("cord", "pressure"):
            try:
                row[kind] = secants(model, kind)
            except MultiscaleError as exc:
                row[kind] = f"{type(exc).__name__}: {exc}"
        print(json.dumps(row), flush=True)


if __name__ == "__main__":
    main()
