"""Convex polygons and cells with walls of finite thickness (pure numpy).

A :class:`ConvexPolygon` is validated at construction: at least three finite,
distinct vertices, not self-intersecting, convex. Its vertices are stored
counter-clockwise. A :class:`Cell` is such a polygon read as the centre-lines of
walls of thickness ``t``: the disks move in its *free region*, the polygon
shrunk by ``t/2`` (DESIGN.md section 2).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from scipy.optimize import linprog

from multiscale._validate import nonnegative_length
from multiscale.errors import GeometryError

__all__ = ["Cell", "ConvexPolygon", "polygon_area"]

_REL_TOL = 1e-9


def polygon_area(vertices: np.ndarray) -> float:
    """Signed area of a simple polygon (shoelace formula), > 0 if counter-clockwise.

    Parameters
    ----------
    vertices : (V, 2) array
    """
    x, y = vertices[:, 0], vertices[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def _frozen(array: np.ndarray) -> np.ndarray:
    array = np.array(array, dtype=float)
    array.flags.writeable = False
    return array


def _segments_cross(p1, p2, q1, q2, tol: float) -> bool:
    """Whether segments p1p2 and q1q2 intersect (touching counts)."""

    def orient(a, b, c):
        return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])

    d1, d2 = orient(q1, q2, p1), orient(q1, q2, p2)
    d3, d4 = orient(p1, p2, q1), orient(p1, p2, q2)
    if ((d1 > tol and d2 < -tol) or (d1 < -tol and d2 > tol)) and (
        (d3 > tol and d4 < -tol) or (d3 < -tol and d4 > tol)
    ):
        return True

    def on_segment(a, b, c):  # c collinear with ab and within its box
        return (
            abs(orient(a, b, c)) <= tol
            and min(a[0], b[0]) - tol <= c[0] <= max(a[0], b[0]) + tol
            and min(a[1], b[1]) - tol <= c[1] <= max(a[1], b[1]) + tol
        )

    return on_segment(q1, q2, p1) or on_segment(q1, q2, p2) or on_segment(p1, p2, q1) or (
        on_segment(p1, p2, q2)
    )


@dataclass(frozen=True, eq=False)
class ConvexPolygon:
    """A convex polygon in the plane, vertices counter-clockwise, lengths in mm.

    Build it with :meth:`from_vertices`, which validates and orients the input.

    Attributes
    ----------
    vertices : (V, 2) array, read-only
    """

    vertices: np.ndarray

    @classmethod
    def from_vertices(cls, vertices, name: str = "polygon") -> ConvexPolygon:
        """Validate ``vertices`` (V >= 3 points, in order) and return the polygon.

        Raises
        ------
        GeometryError
            if there are fewer than 3 vertices, a coordinate is not finite, two
            consecutive vertices coincide, the polygon crosses itself, or it is
            not convex. Collinear consecutive vertices are allowed.
        """
        try:
            points = np.array(vertices, dtype=float)
        except (TypeError, ValueError) as exc:
            raise GeometryError(
                f"{name}: vertices must be a list of [x, y] pairs in mm, got {vertices!r}"
            ) from exc
        if points.ndim != 2 or points.shape[1] != 2:
            raise GeometryError(
                f"{name}: vertices must be a list of [x, y] pairs, got an array of shape "
                f"{points.shape}"
            )
        if len(points) < 3:
            raise GeometryError(f"{name}: needs at least 3 vertices, got {len(points)}")
        if not np.all(np.isfinite(points)):
            raise GeometryError(f"{name}: vertices must be finite numbers, got {points.tolist()}")
        scale = float(np.max(np.ptp(points, axis=0)))
        if scale <= 0.0:
            raise GeometryError(f"{name}: all vertices coincide at {points[0].tolist()}")
        tol = _REL_TOL * scale
        edges = np.roll(points, -1, axis=0) - points
        lengths = np.hypot(edges[:, 0], edges[:, 1])
        short = np.flatnonzero(lengths <= tol)
        if short.size:
            i = int(short[0])
            raise GeometryError(
                f"{name}: vertices {i} and {(i + 1) % len(points)} coincide at "
                f"{points[i].tolist()}; remove the repeated vertex"
            )
        n = len(points)
        for i in range(n):
            for j in range(i + 2, n):
                if i == 0 and j == n - 1:
                    continue  # adjacent through the closing edge
                if _segments_cross(points[i], points[(i + 1) % n], points[j],
                                   points[(j + 1) % n], tol * scale):
                    raise GeometryError(
                        f"{name}: edges {i}-{(i + 1) % n} and {j}-{(j + 1) % n} intersect; "
                        "the polygon must be simple (give its vertices in order around it)"
                    )
        cross = edges[:, 0] * np.roll(edges[:, 1], -1) - edges[:, 1] * np.roll(edges[:, 0], -1)
        cross_tol = tol * scale
        if np.any(cross > cross_tol) and np.any(cross < -cross_tol):
            turn = np.sign(np.sum(cross))
            bad = int(np.flatnonzero(np.sign(cross) == -turn)[0])
            raise GeometryError(
                f"{name}: not convex, the turn at vertex {(bad + 1) % n} "
                f"{points[(bad + 1) % n].tolist()} goes the other way; give a convex polygon"
            )
        area = polygon_area(points)
        if abs(area) <= tol * scale:
            raise GeometryError(f"{name}: vertices are collinear (area {area:g} mm2)")
        if area < 0.0:
            points = points[::-1].copy()
        return cls(_frozen(points))

    # ----------------------------------------------------------------- measures
    @cached_property
    def area(self) -> float:
        """Area in mm2."""
        return polygon_area(self.vertices)

    @cached_property
    def perimeter(self) -> float:
        """Perimeter in mm."""
        return float(np.sum(np.linalg.norm(self.edges, axis=1)))

    @cached_property
    def centroid(self) -> np.ndarray:
        """Area centroid, shape (2,)."""
        x, y = self.vertices[:, 0], self.vertices[:, 1]
        cross = x * np.roll(y, -1) - np.roll(x, -1) * y
        cx = np.sum((x + np.roll(x, -1)) * cross) / (6.0 * self.area)
        cy = np.sum((y + np.roll(y, -1)) * cross) / (6.0 * self.area)
        return _frozen([cx, cy])

    @cached_property
    def edges(self) -> np.ndarray:
        """Edge vectors, edge i from vertex i to vertex i+1, shape (V, 2)."""
        return _frozen(np.roll(self.vertices, -1, axis=0) - self.vertices)

    @cached_property
    def inward_normals(self) -> np.ndarray:
        """Unit normals of the edges pointing into the polygon, shape (V, 2)."""
        e = self.edges
        n = np.stack([-e[:, 1], e[:, 0]], axis=1)
        return _frozen(n / np.linalg.norm(n, axis=1, keepdims=True))

    @cached_property
    def offsets(self) -> np.ndarray:
        """``c`` of the half-planes ``n . x >= c`` whose intersection is the polygon."""
        return _frozen(np.einsum("ij,ij->i", self.inward_normals, self.vertices))

    def signed_distances(self, points: np.ndarray) -> np.ndarray:
        """Distance of each point to the boundary, > 0 inside; shape (P,) for (P, 2)."""
        points = np.atleast_2d(points)
        return np.min(points @ self.inward_normals.T - self.offsets, axis=1)

    def contains(self, points: np.ndarray, margin: float = 0.0) -> np.ndarray:
        """Whether each point lies inside, at least ``margin`` mm from the boundary."""
        return self.signed_distances(points) >= margin

    # ------------------------------------------------------------- operations
    def shrunk(self, distance: float) -> ConvexPolygon:
        """The polygon with every edge moved inward by ``distance`` mm.

        Edges that vanish are dropped. Raises :class:`GeometryError` when
        nothing is left, i.e. ``distance`` is at least the inscribed radius.
        """
        distance = nonnegative_length("distance", distance, GeometryError)
        if distance == 0.0:
            return self
        inradius = self.inscribed_circle()[1]
        if distance >= inradius * (1.0 - 1e-9):
            raise GeometryError(
                f"shrinking by {distance:g} mm leaves nothing: the inscribed radius is "
                f"{inradius:g} mm; use a distance below it"
            )
        points = self.vertices
        for normal, offset in zip(self.inward_normals, self.offsets + distance, strict=True):
            points = _clip(points, normal, offset)
        # drop vertices closer than round-off to their neighbour
        keep = np.linalg.norm(points - np.roll(points, 1, axis=0), axis=1) > 1e-9 * inradius
        return ConvexPolygon.from_vertices(points[keep], name="shrunk polygon")

    def inscribed_circle(self) -> tuple[np.ndarray, float]:
        """Largest circle inside the polygon: centre (2,) and radius (mm).

        The Chebyshev centre, from the linear programme
        ``max r  s.t.  n_i . x - r >= c_i``.
        """
        return self._inscribed

    @cached_property
    def _inscribed(self) -> tuple[np.ndarray, float]:
        normals, offsets = self.inward_normals, self.offsets
        a_ub = np.hstack([-normals, np.ones((len(normals), 1))])
        res = linprog(
            c=[0.0, 0.0, -1.0],
            A_ub=a_ub,
            b_ub=-offsets,
            bounds=[(None, None), (None, None), (0.0, None)],
            method="highs",
        )
        if not res.success:  # pragma: no cover - a validated convex polygon always has one
            raise GeometryError(f"no inscribed circle found: {res.message}")
        return _frozen(res.x[:2]), float(res.x[2])

    def mirrored(self, axis_point: np.ndarray, axis_direction: np.ndarray) -> ConvexPolygon:
        """The polygon reflected about the line through ``axis_point`` along ``axis_direction``."""
        d = np.asarray(axis_direction, dtype=float)
        d = d / np.linalg.norm(d)
        rel = self.vertices - axis_point
        reflected = 2.0 * np.outer(rel @ d, d) - rel + axis_point
        return ConvexPolygon.from_vertices(reflected)


def _clip(points: np.ndarray, normal: np.ndarray, offset: float) -> np.ndarray:
    """Sutherland-Hodgman: the part of a convex polygon where ``normal . x >= offset``."""
    values = points @ normal - offset
    out = []
    n = len(points)
    for i in range(n):
        j = (i + 1) % n
        vi, vj = values[i], values[j]
        if vi >= 0.0:
            out.append(points[i])
        if (vi >= 0.0) != (vj >= 0.0):
            t = vi / (vi - vj)
            out.append(points[i] + t * (points[j] - points[i]))
    return np.array(out)


@dataclass(frozen=True, eq=False)
class Cell:
    """A closed cell: a convex centre-line polygon whose edges are walls of thickness ``t``.

    Attributes
    ----------
    centerline : ConvexPolygon
        The walls' centre-lines, mm.
    wall_thickness : float
        t, mm. The disks see the walls' faces at t/2 from the centre-lines.
    """

    centerline: ConvexPolygon
    wall_thickness: float = 0.0

    def __post_init__(self):
        t = nonnegative_length("wall_thickness", self.wall_thickness, GeometryError)
        object.__setattr__(self, "wall_thickness", t)
        inradius = self.centerline.inscribed_circle()[1]
        if t / 2.0 >= inradius * (1.0 - 1e-9):
            raise GeometryError(
                f"wall_thickness {t:g} mm is too thick for the cell: half of it must be "
                f"below the cell's inscribed radius {inradius:.4g} mm (use wall_thickness "
                f"< {2.0 * inradius:.4g} mm)"
            )

    @classmethod
    def from_vertices(cls, vertices, wall_thickness: float = 0.0, name: str = "cell") -> Cell:
        """A cell from the centre-line vertices (mm) of a convex polygon."""
        return cls(ConvexPolygon.from_vertices(vertices, name=name), wall_thickness)

    @cached_property
    def free_region(self) -> ConvexPolygon:
        """The region the disks' centres and bodies can occupy: centre-lines shrunk by t/2."""
        return self.centerline.shrunk(self.wall_thickness / 2.0)

    @property
    def free_area(self) -> float:
        """Area of the free region, mm2."""
        return self.free_region.area

    @property
    def largest_disk_diameter(self) -> float:
        """Diameter (mm) of the largest disk that fits in the free region."""
        return 2.0 * self.free_region.inscribed_circle()[1]

    def packing_fraction(self, diameters) -> float:
        """Total area of disks of the given diameters (mm) over the free area."""
        d = np.atleast_1d(np.asarray(diameters, dtype=float))
        return float(math.pi / 4.0 * np.sum(d**2) / self.free_area)

    @property
    def wall_nodes(self) -> np.ndarray:
        """Centre-line vertices, shape (V, 2): the endpoints of the wall segments."""
        return self.centerline.vertices

    @cached_property
    def wall_segments(self) -> np.ndarray:
        """Node indices of each wall segment, shape (V, 2), int."""
        n = len(self.centerline.vertices)
        seg = np.stack([np.arange(n), (np.arange(n) + 1) % n], axis=1)
        seg.flags.writeable = False
        return seg
