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
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

from multiscale._validate import finite_number, integer_at_least, positive_length
from multiscale.errors import GeometryError
from multiscale.geometry.polygon import Cell

__all__ = ["CellShape", "outer_nodes", "sized"]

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


def sized(joint_spacing: float, joint_offset: float, free_area_mm2: float,
          largest_disk_mm: float, wall_thickness: float = 2.0, n_cells: int = 16,
          start: tuple[float, float] = (102.46, 147.81)) -> CellShape:
    """The cell of this joint spacing and offset whose free area and largest disk are given.

    Solves the two equations ``A_free(r_in, R_out) = free_area_mm2`` and
    ``D(r_in, R_out) = largest_disk_mm`` for the radii (least squares, from
    ``start``) to a relative :data:`SIZE_RTOL`.

    Raises
    ------
    GeometryError
        if no cell of this spacing and offset has both measures (the message gives
        the closest it came).
    """
    free_area_mm2 = positive_length("free_area_mm2", free_area_mm2, GeometryError)
    largest_disk_mm = positive_length("largest_disk_mm", largest_disk_mm, GeometryError)
    base = CellShape(*start, joint_spacing, joint_offset, wall_thickness, n_cells)

    def residual(radii):
        try:
            c = CellShape(radii[0], radii[1], base.joint_spacing, base.joint_offset,
                          base.wall_thickness, base.n_cells).cell
        except GeometryError:
            return np.array([1.0, 1.0])  # outside the valid shapes: push back
        return np.array([c.free_area / free_area_mm2 - 1.0,
                         c.largest_disk_diameter / largest_disk_mm - 1.0])

    solution = least_squares(residual, np.asarray(start, dtype=float), xtol=1e-15, ftol=1e-15,
                             gtol=1e-15, x_scale=100.0)
    worst = float(np.max(np.abs(residual(solution.x))))
    if worst > SIZE_RTOL:
        raise GeometryError(
            f"no cell with joint_spacing {joint_spacing:g} and joint_offset {joint_offset:g} mm "
            f"has a free area of {free_area_mm2:g} mm2 and a largest disk of {largest_disk_mm:g} "
            f"mm (closest: relative miss {worst:.2g}); change the joints or the targets")
    return CellShape(float(solution.x[0]), float(solution.x[1]), base.joint_spacing,
                     base.joint_offset, base.wall_thickness, base.n_cells)
