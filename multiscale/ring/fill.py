"""What fills the cells of the ring: a packing, random jammed disks, one disk, or nothing.

A fill is written in a short form (:meth:`Fill.parse`):

- ``"PATH/packings.json:K"``: configuration K (counting from 0, densest first; without
  ``:K`` the densest) of a ``packings.json`` written by ``multiscale enumerate``, the
  same in every cell;
- ``"random:25"``: 25 disks jammed separately in every cell, seeded from one master seed;
- ``"disk:44.5"``: one disk of 44.5 mm per cell, at the centre of the largest inscribed
  circle;
- ``"empty"``.

The package ships the enumerated packings of the default cell as package data
(``multiscale/data/packings/N6/packings.json`` and ``N7``): a relative path ending in
``packings/N6/packings.json`` or ``packings/N7/packings.json`` that does not exist (as
``studies/packings/N7/packings.json`` in the study files and ``multiscale run``) is
read from there, from any directory and after ``pip install .``. A path that exists is
read as given.
"""

from __future__ import annotations

import logging
import math
import re
from dataclasses import asdict, dataclass

import numpy as np

from multiscale._validate import integer_at_least, positive
from multiscale.dem.packing import (
    Packing,
    read_packings,
    resolve_packings_path,
    shipped_packings,
)
from multiscale.errors import ConfigError, ConvergenceError, ParameterError
from multiscale.geometry import Ring

__all__ = ["Fill", "FillDisks", "fill_disks", "packing_on_cell", "resolve_packings_path",
           "shipped_packings"]

log = logging.getLogger(__name__)

_FILL_KINDS = ("packing", "random", "single", "empty")
_INDEX = re.compile(r"[+-]?\d+")


@dataclass(frozen=True)
class Fill:
    """What fills the cells.

    Attributes
    ----------
    kind : str
        ``"packing"`` (one configuration of a ``packings.json``, the same in every
        cell), ``"random"`` (jammed packings made separately in every cell),
        ``"single"`` (one disk per cell, at the centre of the largest inscribed
        circle) or ``"empty"``.
    packing : str
        ``"PATH/packings.json[:K]"`` for ``kind="packing"``, as given.
    n_disks : int
        Disks per cell for ``kind="random"``.
    diameter_mm : float
        Diameter for ``kind="single"``.
    seed : int
        Master seed of ``kind="random"``; cell k uses the k-th seed drawn from it.
    """

    kind: str
    packing: str = ""
    n_disks: int = 0
    diameter_mm: float = 0.0
    seed: int = 0

    def __post_init__(self):
        if self.kind not in _FILL_KINDS:
            raise ParameterError(f"fill kind {self.kind!r} is not one of {', '.join(_FILL_KINDS)}")
        if self.kind == "packing":
            if not self.packing:
                raise ParameterError("a packing fill needs packing='PATH/packings.json:K'")
            _split_packing_spec(self.packing)
        if self.kind == "random":
            integer_at_least("n_disks", self.n_disks, 1)
        if self.kind == "single":
            object.__setattr__(self, "diameter_mm",
                               positive("diameter_mm", self.diameter_mm, "mm"))

    @classmethod
    def parse(cls, text: str, seed: int = 0) -> Fill:
        """A fill from its short form.

        ``"empty"``, ``"disk:44.5"`` (one disk of 44.5 mm per cell),
        ``"random:25"`` (25 jammed disks per cell, from ``seed``), or a packing
        ``"PATH/packings.json[:K]"``.
        """
        text = str(text).strip()
        if text == "empty":
            return cls("empty")
        head, _, rest = text.partition(":")
        if head in ("disk", "single"):
            try:
                return cls("single", diameter_mm=float(rest))
            except ValueError:
                raise ParameterError(f"fill {text!r}: give a diameter in mm, e.g. disk:44.5") \
                    from None
        if head == "random":
            if not rest.isdigit():
                raise ParameterError(f"fill {text!r}: give a number of disks, e.g. random:25")
            return cls("random", n_disks=int(rest), seed=int(seed))
        return cls("packing", packing=text)

    @property
    def label(self) -> str:
        if self.kind == "single":
            return f"one {self.diameter_mm:g} mm disk"
        if self.kind == "random":
            return f"{self.n_disks} random disks (seed {self.seed})"
        if self.kind == "packing":
            return f"packing {self.packing}"
        return "empty"

    def read_packing(self) -> Packing:
        """The packing of a ``kind="packing"`` fill, read from its file.

        Raises
        ------
        ConfigError
            if the file does not exist or is malformed, or holds no packing K (the
            message gives the indices that exist).
        """
        if self.kind != "packing":
            raise ParameterError(f"a {self.kind!r} fill has no packing file")
        path, index = _split_packing_spec(self.packing)
        resolved = resolve_packings_path(path)
        packings = read_packings(resolved)
        if not 0 <= index < len(packings):
            held = (f"indices 0..{len(packings) - 1}" if packings else "no packing")
            raise ConfigError(f"fill {self.packing!r}: there is no packing {index}; "
                              f"{str(resolved)!r} holds {len(packings)} ({held})")
        packing = packings[index]
        return packing

    def to_dict(self) -> dict:
        return asdict(self)


def _split_packing_spec(spec: str) -> tuple[str, int]:
    """``(path, index)`` of ``"PATH[:K]"``; K defaults to 0 (the densest packing)."""
    path, sep, index = spec.rpartition(":")
    if sep and _INDEX.fullmatch(index):
        return path, int(index)
    if sep and path.endswith(".json"):
        raise ParameterError(f"fill {spec!r}: the packing index {index!r} is not an integer; "
                             "give PATH/packings.json:K with K = 0 for the densest")
    return spec, 0


def packing_on_cell(ring: Ring, packing: Packing, k: int) -> np.ndarray:
    """Disk centres (mm) of ``packing`` (given in cell 0's frame) mapped onto cell ``k``.

    Raises
    ------
    ConfigError
        if the packing was made for a different cell shape or wall thickness.
    """
    cell0 = ring.cells[0].centerline.vertices
    verts = packing.cell_vertices_mm
    if verts.shape != cell0.shape or not np.allclose(verts, cell0, atol=1e-6, rtol=0):
        raise ConfigError(
            "the packing was made for a different cell: its vertices "
            f"{np.round(verts, 3).tolist()} differ from cell 0 of this ring "
            f"{np.round(cell0, 3).tolist()}; enumerate packings for this ring's cell")
    if abs(packing.wall_thickness_mm - ring.wall_thickness) > 1e-9:
        raise ConfigError(
            f"the packing was made for walls {packing.wall_thickness_mm:g} mm thick, the ring's "
            f"are {ring.wall_thickness:g} mm")
    angle = 2.0 * math.pi * k / ring.n_cells
    c, s = math.cos(angle), math.sin(angle)
    rot = np.array([[c, -s], [s, c]])
    return packing.positions_mm @ rot.T


@dataclass(frozen=True, eq=False)
class FillDisks:
    """The disks of a fill on a ring.

    Attributes
    ----------
    radii_mm : (D,) array
    cells : (D,) int array
        The cell of each disk.
    positions_mm : (D, 2) array
        Disk centres.
    cell_seeds : tuple of int
        The seed of each cell for random fills (empty otherwise).
    """

    radii_mm: np.ndarray
    cells: np.ndarray
    positions_mm: np.ndarray
    cell_seeds: tuple = ()


def fill_disks(ring: Ring, fill: Fill) -> FillDisks:
    """The disks that ``fill`` puts into the cells of ``ring``."""
    n = ring.n_cells
    if fill.kind == "empty":
        return FillDisks(np.zeros(0), np.zeros(0, dtype=np.int64), np.zeros((0, 2)))
    if fill.kind == "single":
        radius = fill.diameter_mm / 2.0
        centre, r_max = ring.cells[0].free_region.inscribed_circle()
        if radius > r_max * 1.05:
            raise ParameterError(
                f"a {fill.diameter_mm:g} mm disk does not fit a cell (largest "
                f"{2 * r_max:.3f} mm, and at most 5% more is allowed as pre-compression)")
        one = Packing(positions_mm=[centre], radii_mm=[radius], phi=0.0,
                      cell_vertices_mm=ring.cells[0].centerline.vertices,
                      wall_thickness_mm=ring.wall_thickness)
        pos = np.vstack([packing_on_cell(ring, one, k) for k in range(n)])
        return FillDisks(np.full(n, radius), np.arange(n, dtype=np.int64), pos)
    if fill.kind == "packing":
        packing = fill.read_packing()
        pos = np.vstack([packing_on_cell(ring, packing, k) for k in range(n)])
        radii = np.tile(packing.radii_mm, n)
        cells = np.repeat(np.arange(n, dtype=np.int64), packing.n_disks)
        return FillDisks(radii, cells, pos)
    return _random_disks(ring, fill)


def _random_disks(ring: Ring, fill: Fill) -> FillDisks:
    """Jammed packings of ``fill.n_disks`` made separately in every cell."""
    from multiscale.dem.jamming import jam

    n = ring.n_cells
    seeds = tuple(int(s) for s in np.random.SeedSequence(fill.seed).generate_state(n))
    radii, cells, pos = [], [], []
    for k in range(n):
        result = jam(ring.cells[k], fill.n_disks, seed=seeds[k])
        if not result.valid:
            raise ConvergenceError(f"jamming {fill.n_disks} disks in cell {k} (seed "
                                   f"{seeds[k]}) failed: {result.reason}")
        radii.append(np.asarray(result.radii_mm, dtype=float))
        pos.append(np.asarray(result.positions_mm, dtype=float))
        cells.append(np.full(len(result.radii_mm), k, dtype=np.int64))
    return FillDisks(np.concatenate(radii), np.concatenate(cells), np.vstack(pos), seeds)
