"""``multiscale validate``: one cell with its disks in the FEM and in the DEM, compared."""

from __future__ import annotations

import math

__all__ = ["register"]


def _disks(text: str):
    """Centres and diameters of ``--fill``: a shipped packing (``N7``, ``N6``, with
    ``:k`` its entry) or ``disk:D``, one disk of diameter D mm on the cell's axis."""
    import numpy as np

    from multiscale.dem.packing import read_packings, shipped_packings
    from multiscale.errors import ParameterError
    from multiscale.fem.cell import symmetric_disk

    if text.startswith("disk:"):
        try:
            diameter = float(text[5:])
        except ValueError:
            raise ParameterError(f"--fill {text!r}: disk:D needs a diameter in mm, e.g. "
                                 "disk:44") from None
        centre, largest = symmetric_disk()
        if not 0 < diameter <= largest:
            raise ParameterError(f"--fill {text!r}: the disk must be > 0 and at most "
                                 f"{largest:.3f} mm (the largest on the cell's axis)")
        return np.array([centre]), np.array([diameter])
    name, _, entry = text.partition(":")
    shipped = shipped_packings()
    if name not in shipped:
        raise ParameterError(f"--fill {text!r}: give one of {', '.join(sorted(shipped))} "
                             "(a shipped packing, ':k' its entry) or disk:D")
    packings = read_packings(shipped[name])
    try:
        k = int(entry or 0)
        packing = packings[k]
    except (ValueError, IndexError):
        raise ParameterError(f"--fill {text!r}: entry must be 0..{len(packings) - 1}") from None
    return packing.positions_mm, 2.0 * packing.radii_mm


#: The ring's default ramp: 20 steps to 0.07 MPa (the cell's: 0.01 and 0.02 MPa).
RING_PRESSURES = [round(0.0035 * k, 4) for k in range(1, 21)]


def _ring_diameter(text: str) -> float:
    """``--fill`` of ``--ring``: ``disk:D`` (one disk of D mm per cell) or ``empty``."""
    from multiscale.errors import ParameterError
    from multiscale.geometry import Ring

    if text == "empty":
        return 0.0
    largest = Ring().largest_disk_diameter
    try:
        diameter = float(text[5:]) if text.startswith("disk:") else math.nan
    except ValueError:
        diameter = math.nan
    if not 0.0 < diameter <= largest:
        raise ParameterError(f"--ring --fill {text!r}: the ring FEM has one disk per cell: "
                             f"give disk:D with 0 < D <= {largest:.3f} mm, or empty")
    return diameter


def _run_ring(args) -> int:
    from multiscale.commands._common import start_message
    from multiscale.fem.validate import check_pressures, ring_summary_text, validate_ring
    from multiscale.io.paths import check_output_dir

    out = check_output_dir(args.out)
    pressures = check_pressures(RING_PRESSURES if args.pressures is None else args.pressures)
    fill = "disk:45" if args.fill is None else args.fill
    diameter = _ring_diameter(fill)
    start_message(args, f"the ring ({fill}) under a {args.load}, {len(pressures)} steps, FEM "
                        f"sector and DEM (hinges at the nodes and at the necks), into {out}",
                  2.0 * len(pressures))
    result = validate_ring(diameter, pressures, load=args.load, out_dir=out,
                           progress=args.progress, large_rotations=args.large_rotations)
    if not args.quiet:
        print(ring_summary_text(result), end="")
    return 0


def _run(args) -> int:
    from multiscale.commands._common import start_message
    from multiscale.fem.validate import (
        COARSE_MESH,
        check_pressures,
        summary_text,
        validate_cell,
        validate_shear,
        write_shear,
    )
    from multiscale.io._atomic import write_atomic
    from multiscale.io.paths import check_output_dir

    if args.ring:
        return _run_ring(args)
    out = check_output_dir(args.out)
    # before the start line: one line of error
    pressures = check_pressures([0.01, 0.02] if args.pressures is None else args.pressures)
    args.fill = "N7" if args.fill is None else args.fill
    centres, diameters = _disks(args.fill)
    start_message(args, f"one cell with {len(diameters)} disks ({args.fill}) at "
                        f"{len(pressures)} pressures, FEM ({'fine' if args.fine else 'coarse'}"
                        f" mesh) and DEM, into {out}", 30.0 * len(pressures))
    result = validate_cell(centres, diameters, pressures, out,
                           mesh={} if args.fine else COARSE_MESH, progress=args.progress,
                           hinge_at_neck=args.hinge_at_neck, friction=args.friction,
                           contact_law=args.contact_law)
    text = summary_text(result)
    if args.shears:
        shear = validate_shear(centres, diameters, args.shears, pressure_mpa=args.shear_pressure,
                               mesh={} if args.fine else COARSE_MESH,
                               hinge_at_neck=args.hinge_at_neck)
        text += write_shear(shear, out)
        write_atomic(out / "summary.md", lambda fh: fh.write(text))
    if not args.quiet:
        print(text, end="")
    return 0


def register(subparsers, common) -> None:
    p = subparsers.add_parser(
        "validate", parents=[common], help="one cell in the FEM and the DEM, compared",
        description="Run one cell of the default ring with its disks under a pressure on its "
                    "outer wall, its corner hubs held, in the FEM (deformable PLA walls with "
                    "their necks and disks, penalty contact, plane stress) and in the ring "
                    "DEM restricted to that cell (FEM-calibrated beams, hinges and contacts); "
                    "write comparison.csv, curves.png, forces.png (DEM against FEM for every "
                    "contact), fem.pvd (displacement, von Mises stress, contact pressure) and "
                    "summary.md (the verdict against the targets: area change within 10 %, "
                    "load-bearing contact forces within 20 %).")
    p.add_argument("--fill", default=None,
                   help="N7 or N6 (the shipped packings; ':k' an entry) or disk:D (one disk "
                        "of D mm on the cell's axis); default N7. With --ring: disk:D (one "
                        "disk per cell) or empty; default disk:45")
    p.add_argument("--pressures", type=float, nargs="+", default=None,
                   metavar="MPA", help="the pressures of the ramp (default 0.01 0.02; with "
                                       "--ring 20 steps of 0.0035 to 0.07)")
    p.add_argument("--friction", type=float, default=0.0, metavar="MU",
                   help="the cell: Coulomb's mu of every contact in both models (the FEM's "
                        "penalty friction, the DEM's tangential springs; default 0)")
    p.add_argument("--contact-law", choices=["power", "linear"], default="power",
                   help="the DEM's FEM-calibrated contacts: the fitted power law (default) "
                        "or the fitted linear springs")
    p.add_argument("--shears", type=float, nargs="+", default=None, metavar="MM",
                   help="the cell also in shear: its outer hubs moved along the tangent by "
                        "these (mm), the inner ones held, in both models (shear.csv, "
                        "shear.png, the stiffness against the hand estimate in summary.md)")
    p.add_argument("--shear-pressure", type=float, default=0.01, metavar="MPA",
                   help="the pressure held during the shear (default 0.01)")
    p.add_argument("--ring", action="store_true",
                   help="the whole ring with one disk per cell (or none) instead of one cell: "
                        "the FEM's sector (exact by the ring's symmetry) against the ring DEM "
                        "with its hinges at the nodes and at the necks; B within 10 %%")
    p.add_argument("--load", choices=["cord", "pressure"], default="cord",
                   help="with --ring: a cord round the ring (tension P R h; default) or a "
                        "pressure on its outer face")
    p.add_argument("--large-rotations", action="store_true",
                   help="with --ring: the FEM geometrically nonlinear (neo-Hookean), as the "
                        "DEM is, so that both see the ring's stability under the cord")
    p.add_argument("--fine", action="store_true",
                   help="the FEM's default mesh (41 thousand unknowns for N7; slow) instead "
                        "of the coarse one (27 thousand)")
    p.add_argument("--hinge-at-neck", action="store_true",
                   help="the DEM's necks at their printed place, 4.3 mm along each wall on "
                        "a rigid hub, instead of at the nodes (the ring's model)")
    p.add_argument("--out", default="results/validate", help="output directory")
    p.set_defaults(func=_run)
