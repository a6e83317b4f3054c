"""The ``multiscale`` command.

Every subcommand has ``--help``; data come out as JSON with ``--json``. An error
that the user caused (a bad value, a bad file) prints one line on stderr and
exits with status 2; ``--debug`` shows the traceback instead.
"""

from __future__ import annotations

import argparse
import json
import logging
import sys

from multiscale import __version__
from multiscale.errors import MultiscaleError

__all__ = ["main"]

EXIT_USAGE = 2


def _common() -> argparse.ArgumentParser:
    parent = argparse.ArgumentParser(add_help=False)
    parent.add_argument("--debug", action="store_true", default=argparse.SUPPRESS,
                        help="show tracebacks and debug logging")
    return parent


def _geometry_table(summary: dict) -> str:
    p = summary["parameters"]
    rows = [
        ("cells", f"{p['n_cells']}"),
        ("inner / outer radius", f"{p['inner_radius']:g} / {p['outer_radius']:g} mm"),
        ("outer segments per cell", f"{p['outer_segments']}"),
        ("wall thickness / height", f"{p['wall_thickness']:g} / {p['height']:g} mm"),
        ("hinge thickness / length", f"{p['hinge_thickness']:g} / {p['hinge_length']:g} mm"),
        ("nodes / bonds / joints", f"{summary['n_nodes']} / {summary['n_bonds']} / "
                                   f"{summary['n_joints']}"),
        ("zero modes (rigidity matrix)", f"{summary['zero_modes']} "
                                         f"({summary['nontrivial_zero_modes']} non-trivial)"),
        ("Maxwell count 2N - Nb", f"{summary['maxwell_zero_modes']}"),
        ("states of self-stress", f"{summary['states_of_self_stress']}"),
        ("cell area (centre-lines)", f"{summary['cell_area_mm2']:.1f} mm2"),
        ("cell free area", f"{summary['cell_free_area_mm2']:.1f} mm2"),
        ("largest disk in a cell", f"{summary['largest_disk_mm']:.3f} mm"),
        ("cavity area", f"{summary['cavity_area_mm2']:.1f} mm2"),
    ]
    rows += [(f"phi of one {d} mm disk", f"{phi:.3f}")
             for d, phi in summary["single_disk_packing_fractions"].items()]
    width = max(len(k) for k, _ in rows)
    return "\n".join(f"{k:<{width}}  {v}" for k, v in rows)


def _cmd_geometry(args) -> int:
    from multiscale.config import ring_from_config

    summary = ring_from_config(args.config).summary()
    if args.json:
        print(json.dumps(summary, indent=2))
    else:
        print(_geometry_table(summary))
    return 0


def _cmd_run(args) -> int:
    # Until the ring study lands, the main job prints the geometry summary.
    return _cmd_geometry(args)


def build_parser() -> argparse.ArgumentParser:
    common = _common()
    parser = argparse.ArgumentParser(
        prog="multiscale",
        description="FEM-plus-DEM model of tessellated granular metamaterials "
                    "(Pashine et al., Extreme Mech. Lett. 2023). Units: mm, N, MPa.",
        parents=[common],
    )
    parser.add_argument("--version", action="version", version=f"multiscale {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)

    p = sub.add_parser("geometry", parents=[common], help="counts and cell measures of the ring",
                       description="Nodes, bonds, zero modes (from the rigidity matrix), the "
                                   "cell's free area, the largest disk and single-disk packing "
                                   "fractions.")
    p.add_argument("--config", metavar="FILE.toml",
                   help="TOML file setting ring parameters (n_cells, inner_radius, ...)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=_cmd_geometry)

    p = sub.add_parser("run", parents=[common], help="the main job (for now: the geometry)",
                       description="Run the default study. Until the ring model lands this "
                                   "prints the geometry summary.")
    p.add_argument("--config", metavar="FILE.toml", help="TOML file setting ring parameters")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=_cmd_run)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point; returns the exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    debug = getattr(args, "debug", False)
    logging.basicConfig(level=logging.DEBUG if debug else logging.WARNING,
                        format="%(levelname)s %(name)s: %(message)s")
    try:
        return args.func(args)
    except MultiscaleError as exc:
        if debug:
            raise
        print(f"multiscale: error: {' '.join(str(exc).split())}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print("multiscale: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
