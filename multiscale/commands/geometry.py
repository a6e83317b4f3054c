"""``multiscale geometry``: counts and cell measures of the ring."""

from __future__ import annotations

import json

__all__ = ["register"]


def geometry_table(summary: dict) -> str:
    """The geometry summary as an aligned two-column table."""
    p = summary["parameters"]
    rows = [
        ("cells", f"{p['n_cells']}"),
        ("inner / outer radius", f"{p['inner_radius']:g} / {p['outer_radius']:g} mm"),
        ("outer segments per cell", f"{p['outer_segments']}"),
        *([("joint spacing / offset", f"{p['joint_spacing'] or 1 / 3:.6g} / "
                                      f"{p['joint_offset']:g} mm")] if "joint_offset" in p else []),
        ("wall thickness / height", f"{p['wall_thickness']:g} / {p['height']:g} mm"),
        ("hinge thickness / length", f"{p['hinge_thickness']:g} / {p['hinge_length']:g} mm"),
        ("hinge fillet / offset from node", f"{summary['hinge']['fillet_radius_mm']:g} / "
                                            f"{summary['hinge']['offset_mm']:g} mm"),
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
    rows += [(f"phi of one {d} mm disk", "does not fit" if phi is None else f"{phi:.3f}")
             for d, phi in summary["single_disk_packing_fractions"].items()]
    width = max(len(k) for k, _ in rows)
    return "\n".join(f"{k:<{width}}  {v}" for k, v in rows)


def _run(args) -> int:
    from multiscale.config import ring_from_config

    summary = ring_from_config(args.config).summary()
    print(json.dumps(summary, indent=2) if args.json else geometry_table(summary))
    return 0


def register(subparsers, common) -> None:
    p = subparsers.add_parser(
        "geometry", parents=[common], help="counts and cell measures of the ring",
        description="Nodes, bonds, zero modes (from the rigidity matrix), the cell's free area, "
                    "the largest disk and single-disk packing fractions.")
    p.add_argument("--config", metavar="FILE.toml",
                   help="TOML file setting ring parameters (n_cells, inner_radius, ...)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=_run)
