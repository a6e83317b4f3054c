"""Reading configuration files (TOML) with errors that name the file and the fix."""

from __future__ import annotations

from pathlib import Path

from multiscale.errors import ConfigError, GeometryError
from multiscale.geometry import Cell, Ring
from multiscale.io.toml import read_toml

__all__ = ["cell_from_config", "read_toml", "ring_from_config"]


def ring_from_config(path: str | Path | None) -> Ring:
    """The ring of a TOML file whose top-level keys are :class:`Ring` parameters.

    A ``[ring]`` table is read instead when the file has one. ``None`` gives the
    default ring.
    """
    if path is None:
        return Ring()
    data = read_toml(path)
    values = data["ring"] if isinstance(data.get("ring"), dict) else data
    try:
        return Ring.from_mapping(values)
    except GeometryError as exc:
        raise GeometryError(f"config file {str(path)!r}: {exc}") from None


def cell_from_config(spec: str | Path | None) -> Cell:
    """The cell named on the command line: ``ring`` (or None), or a TOML file.

    A file with ``vertices = [[x, y], ...]`` (mm) and optionally
    ``wall_thickness`` (mm, default 0) is a user's convex cell; a file without
    ``vertices`` sets ring parameters, and the cell is the ring's cell 0.
    """
    if spec is None or str(spec) == "ring":
        return Ring().cell
    data = read_toml(spec)
    if "vertices" not in data:
        return ring_from_config(spec).cell
    unknown = sorted(set(data) - {"vertices", "wall_thickness"})
    if unknown:
        raise ConfigError(f"cell file {str(spec)!r}: unknown key(s) {', '.join(unknown)}; a "
                          "cell file has vertices = [[x, y], ...] and optionally wall_thickness")
    try:
        return Cell.from_vertices(data["vertices"], data.get("wall_thickness", 0.0),
                                  name=f"cell file {str(spec)!r}")
    except GeometryError as exc:
        raise GeometryError(str(exc)) from None
