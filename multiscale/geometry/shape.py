"""The shape of a ring cell in a few physical parameters, and its size from two measures.

A cell of the 16-cell ring is the wedge between two radial walls, closed by the
inner chord and by an outer wall broken into three elements at two joints
(DESIGN.md section 2). Its centre-lines are fixed by

- ``inner_radius``: the circle of the inner nodes, mm;
- ``outer_radius``: the circle of the outer *corner* nodes (where the radial walls
  meet the outer wall), mm;
- ``joint_spacing`` s: the angle of the middle ("straight") outer element as a
  fraction of the cell's angle 2 pi / n; the joints sit at the fractions
  (1 - s)/2 and (1 + s)/2 of it, symmetric about the cell's bisector (s = 1/3:
  three equal angles, the default ring);
- ``joint_offset``: the joints' radius minus ``outer_radius``, mm (0: the outer
  wall on a circle; > 0 bulges outwards);
- ``wall_thickness`` t, mm: the disks see the walls' faces at t/2.

The densest packings of a cell depend on the shape of its free region alone;
the single-disk packing fractions fix its size. :func:`sized` finds the two
radii that give a free area and a largest disk for a given (s, offset, t): the
size-like constraints are solved exactly, leaving the shape to the enumeration.
There are two such cells (:data:`BRANCHES`): a wide, shallow one whose largest disk
is held between the inner and outer walls (the default ring's kind) and a deep,
narrow one whose largest disk touches both radial walls.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq, linprog, minimize_scalar

from multiscale._validate import finite_number, integer_at_least, positive_length
from multiscale.errors import GeometryError
from multiscale.geometry.polygon import Cell, _clip, polygon_area

__all__ = ["BRANCHES", "CellShape", "outer_nodes", "sized"]

#: The two cells of one area and largest disk (:func:`sized`).
BRANCHES = ("wide", "deep")
#: Relative accuracy to which :func:`sized` meets the free area and the largest disk.
SIZE_RTOL = 1e-9


def outer_nodes(n_cells: int, outer_radius: float, joint_spacing: float,
                joint_offset: float) -> np.ndarray:
    """Outer nodes of a ring with 3 outer elements per cell, shape (3 n_cells, 2), mm.

    Node ``3 k`` is the corner of cells k-1 and k, at angle ``2 pi k / n`` on the
    circle ``outer_radius``; nodes ``3 k + 1`` and ``3 k + 2`` are the joints, at
    ``2 pi (k + (1 -+ s)/2) / n`` on the circle ``outer_radius + joint_offset``.
    """
    wedge = 2.0 * np.pi / n_cells
    k = np.arange(n_cells, dtype=float)
    angles = np.stack([k, k + (1.0 - joint_spacing) / 2.0, k + (1.0 + joint_spacing) / 2.0],
                      axis=1).ravel() * wedge
    radii = np.tile([outer_radius, outer_radius + joint_offset, outer_radius + joint_offset],
                    n_cells)
    return np.stack([radii * np.cos(angles), radii * np.sin(angles)], axis=1)


@dataclass(frozen=True)
class CellShape:
    """The parameters of one ring cell (lengths in mm); see the module's docstring.

    Raises
    ------
    GeometryError
        for a joint spacing outside (0, 1), a non-finite value, or radii in the
        wrong order.
    """

    inner_radius: float = 102.46
    outer_radius: float = 147.81
    joint_spacing: float = 1.0 / 3.0
    joint_offset: float = 0.0
    wall_thickness: float = 2.0
    n_cells: int = 16

    def __post_init__(self):
        set_ = object.__setattr__
        set_(self, "n_cells", integer_at_least("n_cells", self.n_cells, 3, GeometryError))
        for name in ("inner_radius", "outer_radius", "wall_thickness"):
            set_(self, name, positive_length(name, getattr(self, name), GeometryError))
        s = finite_number("joint_spacing", self.joint_spacing, GeometryError)
        if not 0.0 < s < 1.0:
            raise GeometryError(f"joint_spacing must lie in (0, 1) (the middle outer element's "
                                f"share of the cell's angle), got {s!r}")
        set_(self, "joint_spacing", s)
        set_(self, "joint_offset", finite_number("joint_offset", self.joint_offset,
                                                 GeometryError))
        if self.outer_radius + min(self.joint_offset, 0.0) <= self.inner_radius:
            raise GeometryError(f"the outer wall (radius {self.outer_radius:g} mm, joints at "
                                f"{self.outer_radius + self.joint_offset:g} mm) must lie outside "
                                f"the inner radius {self.inner_radius:g} mm")

    def vertices(self) -> np.ndarray:
        """Centre-line vertices of cell 0, in the order of :attr:`Ring.cell_nodes`, (6, 2)."""
        wedge = 2.0 * math.pi / self.n_cells
        outer = outer_nodes(self.n_cells, self.outer_radius, self.joint_spacing,
                            self.joint_offset)
        inner = self.inner_radius * np.array([[1.0, 0.0], [math.cos(wedge), math.sin(wedge)]])
        return np.vstack([inner[:1], outer[:4], inner[1:]])

    @property
    def cell(self) -> Cell:
        """Cell 0 (centre-lines and wall thickness); validates convexity."""
        return Cell.from_vertices(self.vertices(), self.wall_thickness, name="cell shape")

    def ring_parameters(self) -> dict:
        """The :class:`Ring` parameters of this shape (3 outer segments per cell)."""
        return {"n_cells": self.n_cells, "inner_radius": self.inner_radius,
                "outer_radius": self.outer_radius, "outer_segments": 3,
                "joint_spacing": self.joint_spacing, "joint_offset": self.joint_offset,
                "wall_thickness": self.wall_thickness}

    def ring(self, **others):
        """The :class:`Ring` of this shape; ``others`` sets the rest (height, hinges)."""
        from multiscale.geometry.ring import Ring

        return Ring(**self.ring_parameters(), **others)


def _free_polygon(vertices: np.ndarray, wall: float) -> np.ndarray | None:
    """Free region of counter-clockwise centre-lines (no checks), None if not convex/empty."""
    edges = np.roll(vertices, -1, axis=0) - vertices
    turns = edges[:, 0] * np.roll(edges[:, 1], -1) - edges[:, 1] * np.roll(edges[:, 0], -1)
    if np.any(turns < -1e-12 * float(np.max(np.abs(vertices))) ** 2):
        return None
    normals = np.stack([-edges[:, 1], edges[:, 0]], axis=1)
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    points = vertices
    for normal, offset in zip(normals, np.einsum("ij,ij->i", normals, vertices) + wall / 2.0,
                              strict=True):
        points = _clip(points, normal, offset)
        if len(points) < 3:
            return None
    return points


def _free_area(vertices: np.ndarray, wall: float) -> float:
    """Free area (mm2) of counter-clockwise centre-lines, 0 if not convex: no LP, no checks."""
    points = _free_polygon(vertices, wall)
    return 0.0 if points is None else polygon_area(points)


def _largest_disk(vertices: np.ndarray, wall: float) -> float:
    """Diameter (mm) of the largest disk in the free region (one LP, no checks), 0 if none."""
    points = _free_polygon(vertices, wall)
    if points is None:
        return 0.0
    edges = np.roll(points, -1, axis=0) - points
    lengths = np.linalg.norm(edges, axis=1)
    keep = lengths > 1e-12 * float(np.max(lengths))
    normals = np.stack([-edges[keep, 1], edges[keep, 0]], axis=1) / lengths[keep, None]
    offsets = np.einsum("ij,ij->i", normals, points[keep])
    res = linprog([0.0, 0.0, -1.0], A_ub=np.hstack([-normals, np.ones((len(normals), 1))]),
                  b_ub=-offsets, bounds=[(None, None), (None, None), (0.0, None)],
                  method="highs")
    return 2.0 * float(res.x[2]) if res.success else 0.0


def _inner_radius_for_area(outer_radius, area, spacing, offset, wall, n_cells):
    """The inner radius that gives the free area (it falls as r_in grows), or None."""
    top = outer_radius + min(offset, 0.0)

    def excess(r):
        v = CellShape(r, outer_radius, spacing, offset, wall, n_cells).vertices()
        return _free_area(v, wall) - area

    low, high = 0.05 * outer_radius, top * (1.0 - 1e-12)
    if excess(low) < 0.0 or excess(high) > 0.0:
        return None
    return brentq(excess, low, high, xtol=1e-13 * outer_radius, rtol=1e-15)


def sized(joint_spacing: float, joint_offset: float, free_area_mm2: float,
          largest_disk_mm: float, wall_thickness: float = 2.0, n_cells: int = 16,
          branch: str = "wide") -> CellShape:
    """The cell of this joint spacing and offset whose free area and largest disk are given.

    Along the cells of the given free area (``r_in`` solved for each ``R_out``) the
    largest disk rises while the cell is deep and narrow (the disk touches both
    radial walls and the outer wall, the inner chord has room: ``"deep"``), peaks,
    and falls once the cell is wide and shallow (the disk is held between the inner
    chord and the outer wall: ``"wide"``, the default ring). Each branch meets a
    largest disk below the peak once; ``branch`` picks which. Both measures are met
    to a relative :data:`SIZE_RTOL`.

    Raises
    ------
    GeometryError
        if no cell of this spacing and offset has both measures (the message gives
        the largest disk that a cell of this area can hold).
    """
    free_area_mm2 = positive_length("free_area_mm2", free_area_mm2, GeometryError)
    largest_disk_mm = positive_length("largest_disk_mm", largest_disk_mm, GeometryError)
    if branch not in BRANCHES:
        raise GeometryError(f"branch must be one of {', '.join(BRANCHES)}, got {branch!r}")
    base = CellShape(102.46, 147.81, joint_spacing, joint_offset, wall_thickness, n_cells)
    args = (base.joint_spacing, base.joint_offset, base.wall_thickness, base.n_cells)

    def disk(outer_radius):
        r_in = _inner_radius_for_area(outer_radius, free_area_mm2, *args)
        if r_in is None:
            return 0.0
        vertices = CellShape(r_in, outer_radius, *args).vertices()
        return _largest_disk(vertices, base.wall_thickness)

    wedge = 2.0 * math.pi / n_cells
    smallest = math.sqrt(2.0 * free_area_mm2 / wedge)  # a sector of this area
    radii = np.geomspace(0.8 * smallest, 4.0 * smallest, 13)
    disks = np.array([disk(r) for r in radii])
    k = int(np.argmax(disks))
    lo, hi = radii[max(k - 1, 0)], radii[min(k + 1, len(radii) - 1)]
    peak = minimize_scalar(lambda r: -disk(r), bounds=(lo, hi), method="bounded",
                           options={"xatol": 1e-10 * hi})
    r_peak, d_peak = float(peak.x), -float(peak.fun)
    if largest_disk_mm > d_peak:
        raise GeometryError(
            f"no cell with joint_spacing {joint_spacing:g} and joint_offset {joint_offset:g} mm "
            f"has a free area of {free_area_mm2:g} mm2 and a largest disk of "
            f"{largest_disk_mm:g} mm: at that area it holds at most {d_peak:.4g} mm")
    if branch == "deep":
        valid = np.flatnonzero(disks[: k + 1] > 0.0)
        ends = (float(radii[valid[0]]) if valid.size else r_peak, r_peak)
    else:
        ends = (r_peak, float(radii[-1]))
    if (disk(ends[0]) - largest_disk_mm) * (disk(ends[1]) - largest_disk_mm) > 0.0:
        raise GeometryError(
            f"no {branch} cell with joint_spacing {joint_spacing:g} and joint_offset "
            f"{joint_offset:g} mm has a largest disk of {largest_disk_mm:g} mm at a free area "
            f"of {free_area_mm2:g} mm2; try the other branch ({', '.join(BRANCHES)})")
    outer = brentq(lambda r: disk(r) - largest_disk_mm, *ends, xtol=1e-13 * ends[1],
                   rtol=1e-15)
    inner = _inner_radius_for_area(outer, free_area_mm2, *args)
    shape = CellShape(inner, outer, *args)
    cell = shape.cell
    worst = max(abs(cell.free_area / free_area_mm2 - 1.0),
                abs(cell.largest_disk_diameter / largest_disk_mm - 1.0))
    if worst > SIZE_RTOL:  # pragma: no cover - brentq converges to far below it
        raise GeometryError(f"sizing the cell missed by {worst:.2g} (relative); report this")
    return shape
