"""``multiscale show DIR``: draw the unique packings of an enumeration."""

from __future__ import annotations

from pathlib import Path

__all__ = ["register"]


def _run(args) -> int:
    from multiscale.dem.packing import read_packings
    from multiscale.figures.packings import gallery
    from multiscale.io.paths import check_output_file, save_or_fallback

    out = Path(args.dir)
    png = Path(args.png) if args.png else out / "gallery.png"
    check_output_file(png, "--png" if args.png else "the gallery (DIR/gallery.png)")
    packings = read_packings(out / "packings.json")
    title = (f"{packings[0].n_disks if packings else 0} disks: {len(packings)} unique "
             "packings")
    path = save_or_fallback(png, lambda p: gallery(packings, p, title=title), "the gallery")
    print(f"wrote {path}")
    return 0


def register(subparsers, common) -> None:
    p = subparsers.add_parser("show", parents=[common], help="draw an enumeration's packings",
                              description="Draw the unique packings of DIR/packings.json as a "
                                          "gallery with contact lines and phi (PNG).")
    p.add_argument("dir", metavar="DIR", help="output directory of 'multiscale enumerate'")
    p.add_argument("--png", metavar="FILE", help="where to write (default DIR/gallery.png)")
    p.set_defaults(func=_run)
