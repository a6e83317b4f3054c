"""Jammed packings as records, and the ``packings.json`` file format.

``packings.json`` is a JSON list, densest first; each entry::

    {
      "phi": 0.699,                     # packing fraction in the cell's free region
      "count": 1234,                    # trials that ended in this configuration
      "radius_mm": 9.3,                 # when all disks are equal, else null
      "radii_mm": [...],                # one per disk
      "positions_mm": [[x, y], ...],    # disk centres, in the cell's own frame
      "contacts": {"particle_particle": [[j, k], ...],
                   "particle_wall": [[j, edge], ...]},
      "rattlers": [j, ...],
      "pressure": 1e-7,                 # reduced units eps / sigma^2
      "cell": {"vertices_mm": [[x, y], ...], "wall_thickness_mm": 2.0},
      "first_trial": 17                 # the lowest trial index that produced it
    }

For a ring cell the frame is the ring's (origin at the ring's centre, cell 0);
cell k of the ring is cell 0 turned by ``2 pi k / n_cells``. Wall ``edge`` i runs
from vertex i to vertex i + 1 of ``cell.vertices_mm``.
"""

from __future__ import annotations

import logging
import re
from dataclasses import dataclass, replace
from importlib.resources import files
from pathlib import Path

import numpy as np

from multiscale.errors import ConfigError
from multiscale.io.json import read_json, write_json_atomic

__all__ = [
    "Packing",
    "packing_from_spec",
    "read_packings",
    "resolve_packings_path",
    "shipped_packings",
    "write_packings",
]

log = logging.getLogger(__name__)


def _converted(field: str, value, convert):
    """``convert(value)``; a value that does not convert raises a ConfigError naming ``field``."""
    try:
        return convert(value)
    except (TypeError, ValueError) as exc:
        raise ConfigError(f"field {field!r} is malformed ({exc})") from None


def _floats(shape):
    return lambda v: np.asarray(v, dtype=float).reshape(shape)


def _ints(shape):
    return lambda v: np.asarray([] if v is None else v, dtype=np.int64).reshape(shape)


def _bad(field: str, problem: str, values) -> ConfigError:
    flat = np.asarray(values).ravel()
    more = " ..." if flat.size > 6 else ""
    return ConfigError(f"field {field!r} {problem} (got {flat[:6].tolist()}{more})")


def _count(value) -> int:
    if isinstance(value, bool) or int(value) != value:
        raise ValueError(f"{value!r} is not an integer")
    return int(value)


def _check_indices(field: str, values: np.ndarray, upper: int, what: str) -> None:
    if values.size and (values.min() < 0 or values.max() >= upper):
        raise _bad(field, f"has {what} outside 0..{upper - 1}", values)


@dataclass(frozen=True, eq=False)
class Packing:
    """A packing of disks in one convex cell (lengths in mm).

    Checked at construction (a :class:`ConfigError` naming the field): finite
    positions, finite radii > 0 (one per position), 0 <= phi <= 1, a cell of at
    least 3 finite vertices and a finite wall thickness >= 0, a count >= 1, and
    contact and rattler indices that name existing disks and walls.
    """

    positions_mm: np.ndarray
    radii_mm: np.ndarray
    phi: float
    cell_vertices_mm: np.ndarray
    wall_thickness_mm: float
    pressure: float = 0.0
    pp_contacts: np.ndarray = None
    pw_contacts: np.ndarray = None
    rattlers: np.ndarray = None
    count: int = 1
    first_trial: int | None = None

    def __post_init__(self):
        for name, field, convert in (
                ("positions_mm", "positions_mm", _floats((-1, 2))),
                ("radii_mm", "radii_mm", _floats(-1)),
                ("cell_vertices_mm", "cell.vertices_mm", _floats((-1, 2))),
                ("pp_contacts", "contacts.particle_particle", _ints((-1, 2))),
                ("pw_contacts", "contacts.particle_wall", _ints((-1, 2))),
                ("rattlers", "rattlers", _ints(-1)),
                ("phi", "phi", float), ("wall_thickness_mm", "cell.wall_thickness_mm", float),
                ("pressure", "pressure", float), ("count", "count", _count)):
            object.__setattr__(self, name, _converted(field, getattr(self, name), convert))
        self._check()

    def _check(self) -> None:
        n = len(self.positions_mm)
        if not np.all(np.isfinite(self.positions_mm)):
            raise _bad("positions_mm", "must be finite numbers in mm", self.positions_mm)
        if len(self.radii_mm) != n:
            raise ConfigError(f"packing has {n} positions but {len(self.radii_mm)} radii; give "
                              "one radius per disk (radii_mm) or radius_mm for all")
        if not np.all(np.isfinite(self.radii_mm)) or np.any(self.radii_mm <= 0.0):
            raise _bad("radii_mm", "must be finite and > 0 mm", self.radii_mm)
        if not (np.isfinite(self.phi) and 0.0 <= self.phi <= 1.0):
            raise _bad("phi", "must be a packing fraction in [0, 1]", self.phi)
        if len(self.cell_vertices_mm) < 3 or not np.all(np.isfinite(self.cell_vertices_mm)):
            raise _bad("cell.vertices_mm", "must be at least 3 finite [x, y] vertices in mm",
                       self.cell_vertices_mm)
        if not (np.isfinite(self.wall_thickness_mm) and self.wall_thickness_mm >= 0.0):
            raise _bad("cell.wall_thickness_mm", "must be finite and >= 0 mm",
                       self.wall_thickness_mm)
        if not np.isfinite(self.pressure):
            raise _bad("pressure", "must be finite", self.pressure)
        if self.count < 1:
            raise _bad("count", "must be an integer >= 1", self.count)
        _check_indices("contacts.particle_particle", self.pp_contacts, n, "disks")
        _check_indices("contacts.particle_wall", self.pw_contacts[:, 0], n, "disks")
        _check_indices("contacts.particle_wall", self.pw_contacts[:, 1],
                       len(self.cell_vertices_mm), "walls")
        _check_indices("rattlers", self.rattlers, n, "disks")

    @property
    def n_disks(self) -> int:
        return len(self.radii_mm)

    @property
    def monodisperse(self) -> bool:
        return bool(np.all(self.radii_mm == self.radii_mm[0]))

    def with_count(self, count: int) -> Packing:
        return replace(self, count=int(count))

    def to_dict(self) -> dict:
        return {
            "phi": float(self.phi),
            "count": int(self.count),
            "radius_mm": float(self.radii_mm[0]) if self.monodisperse else None,
            "radii_mm": self.radii_mm.tolist(),
            "positions_mm": self.positions_mm.tolist(),
            "contacts": {"particle_particle": self.pp_contacts.tolist(),
                         "particle_wall": self.pw_contacts.tolist()},
            "rattlers": self.rattlers.tolist(),
            "pressure": float(self.pressure),
            "cell": {"vertices_mm": self.cell_vertices_mm.tolist(),
                     "wall_thickness_mm": float(self.wall_thickness_mm)},
            "first_trial": self.first_trial,
        }

    @classmethod
    def from_dict(cls, data: dict, source: str = "packing") -> Packing:
        """The packing of one ``packings.json`` entry; errors name ``source`` and the field."""
        needs = "an entry needs phi, positions_mm, radii_mm or radius_mm, and cell"
        try:
            for name, kind in (("", dict), ("cell", dict), ("contacts", dict)):
                value = data if not name else data.get(name, {})
                if not isinstance(value, kind):
                    raise ConfigError(f"field {name or 'entry'!r} is not a JSON object (got "
                                      f"{type(value).__name__}); {needs}")
            positions = data["positions_mm"]
            radii = data.get("radii_mm")
            if radii is None:
                radii = [data["radius_mm"]] * _converted("positions_mm", positions, len)
            cell, contacts = data["cell"], data.get("contacts", {})
            return cls(
                positions_mm=positions, radii_mm=radii, phi=data["phi"],
                cell_vertices_mm=cell["vertices_mm"],
                wall_thickness_mm=cell.get("wall_thickness_mm", 0.0),
                pressure=data.get("pressure", 0.0),
                pp_contacts=contacts.get("particle_particle", []),
                pw_contacts=contacts.get("particle_wall", []),
                rattlers=data.get("rattlers", []), count=data.get("count", 1),
                first_trial=data.get("first_trial"),
            )
        except ConfigError as exc:
            raise ConfigError(f"{source}: {exc}") from None
        except KeyError as exc:
            raise ConfigError(f"{source}: field {exc.args[0]!r} is missing; {needs}") from None


def write_packings(path: str | Path, packings) -> Path:
    """Write packings (densest first, as given) to ``path`` atomically."""
    return write_json_atomic(path, [p.to_dict() for p in packings])


def read_packings(path: str | Path) -> list[Packing]:
    """Read a ``packings.json``; a missing or malformed file raises :class:`ConfigError`."""
    path = Path(path)
    data = read_json(path, "packings file", "'multiscale enumerate ... --out DIR'")
    if not isinstance(data, list):
        raise ConfigError(f"packings file {str(path)!r} must hold a JSON list of packings")
    return [Packing.from_dict(d, source=f"entry {i} of {str(path)!r}") for i, d in enumerate(data)]


def packing_from_spec(spec: str) -> Packing:
    """The packing named by ``"PATH/packings.json:K"`` (K counts from 0, densest first).

    Without ``:K`` the densest packing (K = 0) is taken; a path is resolved as
    :func:`resolve_packings_path` says (the shipped packings from any directory).
    """
    path, _, index = str(spec).rpartition(":")
    if not path or not re.fullmatch(r"\s*[+-]?\d+\s*", index):
        if path and Path(path).is_file():
            raise ConfigError(f"{spec!r}: the packing index {index!r} is not an integer; give "
                              f"{path}:K with K = 0 (the densest), 1, ...")
        path, index = str(spec), "0"
    k = int(index)
    if k < 0:
        raise ConfigError(f"{spec!r}: the packing index {k} is negative; K counts from 0 (the "
                          f"densest packing): give {path}:0, {path}:1, ...")
    packings = read_packings(resolve_packings_path(path))
    if not 0 <= k < len(packings):
        raise ConfigError(f"{spec!r}: packing {k} does not exist; {path!r} holds "
                          f"{len(packings)} packings (0..{len(packings) - 1})")
    return packings[k]


def shipped_packings() -> dict[str, Path]:
    """The ``packings.json`` files shipped as package data, by folder (``"N6"``, ``"N7"``)."""
    root = files("multiscale") / "data" / "packings"
    found = {}
    for folder in sorted(root.iterdir(), key=lambda t: t.name):
        candidate = folder / "packings.json"
        if candidate.is_file():
            found[folder.name] = Path(str(candidate))
    return found


def resolve_packings_path(path: str | Path) -> Path:
    """``path`` if it exists, else the shipped file of a relative ``.../packings/NK/packings.json``.

    Raises
    ------
    ConfigError
        if ``path`` does not exist and names no shipped file.
    """
    candidate = Path(path)
    if candidate.exists() or candidate.is_absolute():
        return candidate
    parts = candidate.parts
    if len(parts) >= 3 and parts[-3] == "packings" and parts[-1] == "packings.json":
        shipped = shipped_packings()
        if parts[-2] in shipped:
            log.info("%s: reading the shipped %s", path, shipped[parts[-2]])
            return shipped[parts[-2]]
        raise ConfigError(
            f"packings file {str(path)!r} does not exist, and the package ships only "
            f"{', '.join(f'packings/{n}/packings.json' for n in shipped)}; write one with "
            "'multiscale enumerate ... --out DIR'")
    return candidate
