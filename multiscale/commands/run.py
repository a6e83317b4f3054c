"""``multiscale run``: the main job."""

from __future__ import annotations

__all__ = ["register"]


def _run(args) -> int:
    # Until the ring study lands, the main job prints the geometry summary.
    from multiscale.commands.geometry import _run as geometry

    return geometry(args)


def register(subparsers, common) -> None:
    p = subparsers.add_parser(
        "run", parents=[common], help="the main job (for now: the geometry summary)",
        description="Run the default study. Until the ring model lands this prints the "
                    "geometry summary.")
    p.add_argument("--config", metavar="FILE.toml", help="TOML file setting ring parameters")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=_run)
