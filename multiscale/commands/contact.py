"""``multiscale contact``: force-approach curve of a contact by the FEM."""

from __future__ import annotations

import json
import math

from multiscale.errors import ParameterError

__all__ = ["register", "parse_forces"]


def parse_forces(text: str) -> list[float]:
    """``"1,5,10"`` -> ``[1.0, 5.0, 10.0]`` (sorted); raises ParameterError otherwise."""
    try:
        forces = [float(item) for item in text.split(",") if item.strip()]
    except ValueError:
        forces = []
    if not forces or any(not math.isfinite(f) or f <= 0.0 for f in forces):
        raise ParameterError(f"--forces must be positive numbers in N separated by commas, "
                             f"e.g. --forces 1,10,50; got {text!r}")
    if len(set(forces)) != len(forces):
        raise ParameterError(f"--forces has a repeated value: {text!r}; give each force once")
    return sorted(forces)


def _table(rows) -> str:
    head = ("force N", "approach um", "half-width um", "Hertz um", "peak MPa", "Hertz MPa",
            "Newton")
    lines = ["  ".join(f"{h:>13}" for h in head)]
    for r in rows:
        lines.append("  ".join(f"{v:>13}" for v in (
            f"{r['force_N']:.4g}", f"{1e3 * r['approach_mm']:.4f}",
            f"{1e3 * r['half_width_mm']:.3f}", f"{1e3 * r['hertz_half_width_mm']:.3f}",
            f"{r['peak_pressure_mpa']:.2f}", f"{r['hertz_peak_pressure_mpa']:.2f}",
            f"{r['newton_iterations']}")))
    return "\n".join(lines)


def _run(args) -> int:
    from multiscale.fem._output import write_experiment
    from multiscale.fem.experiments import ContactSetup, contact_curve
    from multiscale.fem.materials import Material
    from multiscale.io.paths import check_output_dir

    if args.out:
        check_output_dir(args.out, "--out")
    forces = parse_forces(args.forces)
    material = Material(args.youngs, args.poisson, args.plane)
    setup = ContactSetup(case=args.case, diameter_mm=args.diameter, thickness_mm=args.thickness,
                         particle=material, wall=material, mesh_size_mm=args.mesh_size)
    curve = contact_curve(setup, forces, progress=args.progress, keep_fields=bool(args.out))
    if args.out:
        write_experiment(curve, args.out, args.case)
    rows = curve.rows()
    print(json.dumps(rows, indent=2) if args.json else _table(rows))
    return 0


def register(subparsers, common) -> None:
    p = subparsers.add_parser(
        "contact", parents=[common], help="FEM force-approach curve of a contact",
        description="Press a deformable disk between rigid plates, on another disk or on a PLA "
                    "wall (2D FEM, penalty contact, Newton load stepping) and report the "
                    "approach, the contact half-width and the peak pressure at each force, "
                    "with Hertz's line-contact values. Units: mm, N, MPa. Meshes are cached "
                    "under $MULTISCALE_CACHE_DIR (default ~/.cache/multiscale).")
    p.add_argument("--case", choices=("disk-plates", "disk-disk", "disk-wall"),
                   default="disk-plates", help="the contact (default disk-plates)")
    p.add_argument("--diameter", type=float, default=20.0, metavar="MM",
                   help="disk diameter (default 20)")
    p.add_argument("--thickness", type=float, default=10.0, metavar="MM",
                   help="height of the parts, out of plane (default 10)")
    p.add_argument("--youngs", type=float, default=3500.0, metavar="MPA",
                   help="Young's modulus of disks and wall (default 3500, solid PLA)")
    p.add_argument("--poisson", type=float, default=0.35, metavar="NU",
                   help="Poisson's ratio (default 0.35)")
    p.add_argument("--forces", default="1,5,10,20,50", metavar="F1,F2,...",
                   help="contact forces in N (default 1,5,10,20,50); refused beyond the "
                        "small-strain range (peak contact strain p0/E > 0.02: 440 N for the "
                        "default disk between plates), a warning past 0.01")
    p.add_argument("--plane", choices=("stress", "strain"), default="stress",
                   help="2D idealisation (default stress)")
    p.add_argument("--mesh-size", type=float, default=None, metavar="MM",
                   help="element size at the contact (default: the Hertz half-width at the "
                        "smallest force / 8; refused above half of it)")
    p.add_argument("--out", metavar="DIR", help="write CSV, PNG and ParaView fields (PVD/VTU)")
    p.add_argument("--json", action="store_true", help="print a JSON list, one object per force")
    p.add_argument("--progress", action="store_true", help="show a progress bar")
    p.set_defaults(func=_run)
