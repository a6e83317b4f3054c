"""``multiscale export``: the ring and its disks as files a slicer reads (STL, 3MF, STEP)."""

from __future__ import annotations

import json

__all__ = ["register"]


def _table(result) -> str:
    lines = list(result.messages())
    width = max(len(str(f.path)) for f in result.files)
    for f in result.files:
        size = " x ".join(f"{v:.1f}" for v in f.size)
        extra = f", {f.objects} objects" if f.objects > 1 else ""
        lines.append(f"{str(f.path):<{width}}  {f.part}: volume {f.volume_mm3:.6g} mm3, "
                     f"box {size} mm{extra}")
    lines.append(f"{len(result.files)} files in {result.seconds:.1f} s")
    return "\n".join(lines)


def _run(args) -> int:
    from multiscale.config import ring_from_config
    from multiscale.dem.packing import packing_from_spec
    from multiscale.export import Bed, DiskFill, export_printable
    from multiscale.io.paths import check_output_dir

    check_output_dir(args.out, "--out")
    ring = ring_from_config(args.config)
    disks = None
    if args.fill is not None:
        disks = DiskFill.from_packing(ring, packing_from_spec(args.fill), args.clearance)
    elif args.disk_diameter is not None:
        disks = DiskFill.single(ring, args.disk_diameter, args.clearance)
    result = export_printable(ring, args.out, disks, formats=args.formats.split(","),
                              layout=args.layout, bed=Bed.parse(args.bed))
    if args.json:
        print(json.dumps({
            "ring_fits_bed": result.ring_fits_bed, "arcs": result.arcs,
            "messages": result.messages(), "seconds": result.seconds,
            "files": [{"path": str(f.path), "part": f.part, "volume_mm3": f.volume_mm3,
                       "bbox_min_mm": f.bbox_min, "bbox_max_mm": f.bbox_max,
                       "objects": f.objects} for f in result.files]}, indent=2))
    else:
        print(_table(result))
    return 0


def register(subparsers, common) -> None:
    from multiscale.export.disks import DEFAULT_CLEARANCE_MM

    p = subparsers.add_parser(
        "export", parents=[common], help="printable ring and disks (STL, 3MF, STEP)",
        description="Build the wall ring with its flexure hinges and the disks as solids "
                    "(gmsh/OpenCASCADE) and write them as STL, 3MF and STEP, in mm. When the "
                    "ring does not fit the bed it is also written as arcs of whole cells "
                    "joined by lap joints with pins.")
    p.add_argument("--config", metavar="FILE.toml", help="TOML file setting ring parameters")
    fill = p.add_mutually_exclusive_group()
    fill.add_argument("--fill", metavar="DIR/packings.json:K",
                      help="disks of packing K (from 0, densest first) in every cell")
    fill.add_argument("--disk-diameter", metavar="MM", type=float,
                      help="one disk of this diameter per cell, at the cell's inscribed centre")
    p.add_argument("--clearance", metavar="MM", type=float, default=DEFAULT_CLEARANCE_MM,
                   help=f"printed disks are this much smaller in diameter "
                        f"(default {DEFAULT_CLEARANCE_MM:g})")
    p.add_argument("--formats", default="stl,3mf,step", metavar="LIST",
                   help="comma-separated: stl, 3mf, step (default all)")
    p.add_argument("--layout", choices=("assembled", "plate"), default="assembled",
                   help="assembled: the ring's frame with disks in the cells; plate: parts "
                        "laid out on the bed")
    p.add_argument("--bed", default="250x210", metavar="WxH",
                   help="print bed in mm (default 250x210, the Prusa i3 MK3S)")
    p.add_argument("--out", required=True, metavar="DIR", help="directory to write into")
    p.add_argument("--json", action="store_true", help="print the files written as JSON")
    p.set_defaults(func=_run)
