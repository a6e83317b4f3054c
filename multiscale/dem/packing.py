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

from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from multiscale.errors import ConfigError
from multiscale.io.json import read_json, write_json_atomic

__all__ = ["Packing", "packing_from_spec", "read_packings", "write_packings"]


def _int_pairs(values) -> np.ndarray:
    return np.asarray(values, dtype=np.int64).reshape(-1, 2)


@dataclass(frozen=True, eq=False)
class Packing:
    """A packing of disks in one convex cell (lengths in mm)."""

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
        set_ = object.__setattr__
        set_(self, "positions_mm", np.asarray(self.positions_mm, dtype=float).reshape(-1, 2))
        set_(self, "radii_mm", np.asarray(self.radii_mm, dtype=float).reshape(-1))
        set_(self, "cell_vertices_mm", np.asarray(self.cell_vertices_mm, dtype=float)
             .reshape(-1, 2))
        set_(self, "pp_contacts", _int_pairs([] if self.pp_contacts is None else self.pp_contacts))
        set_(self, "pw_contacts", _int_pairs([] if self.pw_contacts is None else self.pw_contacts))
        set_(self, "rattlers", np.asarray([] if self.rattlers is None else self.rattlers,
                                          dtype=np.int64).reshape(-1))
        if len(self.radii_mm) != len(self.positions_mm):
            raise ConfigError(f"packing has {len(self.positions_mm)} positions but "
                              f"{len(self.radii_mm)} radii")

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
        try:
            radii = data.get("radii_mm")
            if radii is None:
                radii = [data["radius_mm"]] * len(data["positions_mm"])
            contacts = data.get("contacts", {})
            cell = data["cell"]
            return cls(
                positions_mm=data["positions_mm"], radii_mm=radii, phi=float(data["phi"]),
                cell_vertices_mm=cell["vertices_mm"],
                wall_thickness_mm=float(cell.get("wall_thickness_mm", 0.0)),
                pressure=float(data.get("pressure", 0.0)),
                pp_contacts=contacts.get("particle_particle", []),
                pw_contacts=contacts.get("particle_wall", []),
                rattlers=data.get("rattlers", []), count=int(data.get("count", 1)),
                first_trial=data.get("first_trial"),
            )
        except (KeyError, TypeError, ValueError) as exc:
            raise ConfigError(f"{source} is malformed ({type(exc).__name__}: {exc}); it needs "
                              "phi, positions_mm, radii_mm or radius_mm, and cell") from None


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

    Without ``:K`` the densest packing (K = 0) is taken.
    """
    path, _, index = str(spec).rpartition(":")
    if not path or not index.isdigit():
        path, index = str(spec), "0"
    packings = read_packings(path)
    k = int(index)
    if not 0 <= k < len(packings):
        raise ConfigError(f"{spec!r}: packing {k} does not exist; {path!r} holds "
                          f"{len(packings)} packings (0..{len(packings) - 1})")
    return packings[k]
