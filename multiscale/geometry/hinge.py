r"""The flexure hinge at each end of every wall: one outline for the FEM and the print.

A wall of thickness ``t`` runs from node to node. Near each end it is cut down
to a *neck* of thickness ``t_h``: seen from the node, the wall keeps its full
thickness for ``offset`` (the hub side, clear of the other walls at the node),
then a *notch* on each face cuts it to ``t_h`` over the neck length ``L_h``, with
its two inner corners rounded to the fillet radius ``r_f`` (capped at the notch
depth ``d = (t - t_h)/2``)::

      y = t/2  ________            _______________ face
                 hub   |          |
                        \________/    <- fillet r_f, neck y = t_h/2
      node x=0   offset   r_f L_h r_f

Wall-local frame: ``x`` along the wall from the node, ``y`` across it, the
centre-line at ``y = 0``. The notch spans ``x in [offset, offset + L_h + 2 r_f]``;
the neck is exactly ``t_h`` thick over ``[offset + r_f, offset + r_f + L_h]``.
Its area in closed form: a notch removes ``d (L_h + 2 r_f) - (2 - pi/2) r_f^2``.

:meth:`Hinge.end_outline` (one wall end) and :meth:`Hinge.wall_outline` (a wall
from node to node, a hinge at each end) return an :class:`Outline`: a closed,
counter-clockwise loop of named lines and circular arcs (mm) that gmsh draws
for the FEM meshes (:mod:`multiscale.fem.meshing`) and for the printed solids
(:mod:`multiscale.export`); :meth:`Outline.placed` puts it on a wall of the ring.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from multiscale._validate import nonnegative_length, positive_length
from multiscale.errors import GeometryError

__all__ = ["DISK_CLEARANCE_MM", "Arc", "Hinge", "Line", "Outline", "hub_radii",
           "smallest_offsets"]

#: Diameter clearance of a printed disk, mm: disks are printed this much smaller than
#: the packing's, so that a jammed packing goes into its printed cell (the export) and
#: the ring model places them so (:class:`multiscale.ring.structure.AsBuilt`).
DISK_CLEARANCE_MM = 0.3

#: Notches must clear the node's other walls by this far past the wall face (times t).
_OVERCUT = 0.05
#: Margin (times t) of the hub zone past the hub, and between the hub zone and a notch.
_ZONE_MARGIN = 0.1
_NOTCH_GAP = 0.25


# ------------------------------------------------------------------- curves
def _point(p) -> tuple[float, float]:
    return float(p[0]), float(p[1])


@dataclass(frozen=True)
class Line:
    """A straight segment from ``start`` to ``end`` (mm), with the name of its boundary."""

    start: tuple[float, float]
    end: tuple[float, float]
    name: str = ""

    def points(self, max_angle: float = 0.0) -> np.ndarray:
        """Its start point, shape (1, 2) (the end is the next curve's start); ``max_angle``
        is ignored (for the same signature as :meth:`Arc.points`)."""
        return np.array([self.start])

    def area_term(self) -> float:
        """``1/2 \\oint (x dy - y dx)`` along the segment (Green), mm2."""
        (x0, y0), (x1, y1) = self.start, self.end
        return 0.5 * (x0 * y1 - x1 * y0)

    def distance(self, points: np.ndarray) -> np.ndarray:
        """Distance of each point (P, 2) to the segment, mm."""
        a, b = np.asarray(self.start), np.asarray(self.end)
        d = b - a
        u = np.clip((points - a) @ d / max(float(d @ d), 1e-300), 0.0, 1.0)
        return np.linalg.norm(points - (a + u[:, None] * d), axis=1)

    def mapped(self, fn) -> Line:
        return Line(_point(fn(self.start)), _point(fn(self.end)), self.name)

    def reversed(self) -> Line:
        return Line(self.end, self.start, self.name)

    @property
    def length(self) -> float:
        return math.dist(self.start, self.end)


@dataclass(frozen=True)
class Arc:
    """A circular arc (less than half a turn) from ``start`` to ``end`` about ``centre``."""

    start: tuple[float, float]
    centre: tuple[float, float]
    end: tuple[float, float]
    name: str = ""

    @property
    def radius(self) -> float:
        return math.dist(self.start, self.centre)

    @property
    def sweep(self) -> float:
        """Signed angle from start to end about the centre, in (-pi, pi) (> 0 counter-clockwise)."""
        (cx, cy), (x0, y0), (x1, y1) = self.centre, self.start, self.end
        a0, a1 = math.atan2(y0 - cy, x0 - cx), math.atan2(y1 - cy, x1 - cx)
        return (a1 - a0 + math.pi) % (2.0 * math.pi) - math.pi

    def points(self, max_angle: float = math.pi / 48.0) -> np.ndarray:
        """Points from the start along the arc, one every ``max_angle`` radians at most
        (the end excluded), shape (n, 2)."""
        (cx, cy), (x0, y0) = self.centre, self.start
        sweep = self.sweep
        n = max(1, math.ceil(abs(sweep) / max_angle)) if max_angle > 0 else 1
        a = math.atan2(y0 - cy, x0 - cx) + sweep * np.arange(n) / n
        return np.column_stack([cx + self.radius * np.cos(a), cy + self.radius * np.sin(a)])

    def distance(self, points: np.ndarray) -> np.ndarray:
        """Distance of each point (P, 2) to the arc, mm."""
        c = np.asarray(self.centre)
        rel = points - c
        a0 = math.atan2(self.start[1] - c[1], self.start[0] - c[0])
        sweep = self.sweep
        # angle of each point from the start, in the sweep's direction, in [0, 2 pi)
        turn = np.mod((np.arctan2(rel[:, 1], rel[:, 0]) - a0) * np.sign(sweep), 2.0 * math.pi)
        on_arc = np.abs(np.linalg.norm(rel, axis=1) - self.radius)
        ends = np.minimum(np.linalg.norm(points - self.start, axis=1),
                          np.linalg.norm(points - self.end, axis=1))
        return np.where(turn <= abs(sweep), on_arc, ends)

    def area_term(self) -> float:
        """``1/2 \\oint (x dy - y dx)`` along the arc, exact, mm2."""
        (cx, cy), (x0, y0), (x1, y1) = self.centre, self.start, self.end
        return 0.5 * (cx * (y1 - y0) - cy * (x1 - x0)) + 0.5 * self.radius**2 * self.sweep

    def mapped(self, fn) -> Arc:
        return Arc(_point(fn(self.start)), _point(fn(self.centre)), _point(fn(self.end)),
                   self.name)

    def reversed(self) -> Arc:
        return Arc(self.end, self.centre, self.start, self.name)

    @property
    def length(self) -> float:
        return self.radius * abs(self.sweep)


@dataclass(frozen=True)
class Outline:
    """A closed loop of :class:`Line` and :class:`Arc` curves, counter-clockwise, mm.

    ``curves[i].end`` is ``curves[i + 1].start``; ``names`` name the boundaries
    that a mesh or a condition refers to.
    """

    curves: tuple

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(dict.fromkeys(c.name for c in self.curves))

    def curves_named(self, name: str) -> tuple:
        return tuple(c for c in self.curves if c.name == name)

    @property
    def area(self) -> float:
        """Enclosed area (exact, Green's theorem over lines and arcs), mm2."""
        return float(sum(c.area_term() for c in self.curves))

    def distance(self, points) -> np.ndarray:
        """Distance of each point (P, 2) to the outline's boundary, mm."""
        points = np.atleast_2d(np.asarray(points, dtype=float))
        return np.min([c.distance(points) for c in self.curves], axis=0)

    def points(self, max_angle: float = math.pi / 48.0) -> np.ndarray:
        """The loop as a polygon: every corner, arcs split every ``max_angle`` rad, (P, 2)."""
        return np.vstack([c.points(max_angle) for c in self.curves])

    def mapped(self, matrix, shift=(0.0, 0.0)) -> Outline:
        """The outline under ``x -> matrix @ x + shift``; a reflection keeps the loop
        counter-clockwise (the curves are reversed)."""
        m = np.asarray(matrix, dtype=float)
        b = np.asarray(shift, dtype=float)

        def fn(p):
            return m @ np.asarray(p, dtype=float) + b

        curves = [c.mapped(fn) for c in self.curves]
        if np.linalg.det(m) < 0.0:
            curves = [c.reversed() for c in reversed(curves)]
        return Outline(tuple(curves))

    def to_occ(self, occ, z: float = 0.0) -> tuple[int, dict[str, list[int]]]:
        """Draw the outline as a plane surface in a gmsh OpenCASCADE kernel ``occ``
        (``gmsh.model.occ``, passed in: this module does not import gmsh).

        Returns the surface's tag and, for each name, the tags of its curves. The arcs'
        centre points are removed once the surface is built (no stray mesh nodes).
        """
        first = occ.addPoint(*self.curves[0].start, z)
        start, tags, centres = first, [], []
        for k, curve in enumerate(self.curves):
            end = first if k == len(self.curves) - 1 else occ.addPoint(*curve.end, z)
            if isinstance(curve, Arc):
                centres.append(occ.addPoint(*curve.centre, z))
                tags.append(occ.addCircleArc(start, centres[-1], end))
            else:
                tags.append(occ.addLine(start, end))
            start = end
        surface = occ.addPlaneSurface([occ.addCurveLoop(tags)])
        if centres:
            occ.remove([(0, c) for c in centres])
        named: dict[str, list[int]] = {}
        for curve, tag in zip(self.curves, tags, strict=True):
            named.setdefault(curve.name, []).append(tag)
        return surface, named

    def placed(self, origin, toward) -> Outline:
        """The outline with its local x axis from ``origin`` toward the point ``toward``
        and its y axis 90 degrees counter-clockwise from it (a rigid motion)."""
        origin = np.asarray(origin, dtype=float)
        d = np.asarray(toward, dtype=float) - origin
        d = d / np.linalg.norm(d)
        return self.mapped(np.array([[d[0], -d[1]], [d[1], d[0]]]), origin)


def _loop(curves) -> Outline:
    """An outline from curves in order, dropping those of zero length."""
    kept = tuple(c for c in curves if c.length > 1e-12)
    return Outline(kept)


# -------------------------------------------------------------------- hinge
@dataclass(frozen=True)
class Hinge:
    """The flexure hinge at each wall end (see the module docstring), mm.

    Parameters
    ----------
    thickness_mm : float
        Neck thickness t_h (``t_h = t`` means no notch).
    length_mm : float
        Length of the part of the neck that is exactly t_h thick, L_h.
    fillet_radius_mm : float
        Radius of the notch's inner corners; capped at the notch depth when drawn.
    offset_mm : float
        Distance along the wall from the node to the start of the notch.
    """

    thickness_mm: float = 0.6
    length_mm: float = 3.0
    fillet_radius_mm: float = 0.5
    offset_mm: float = 2.277  # that of the default Ring (Ring().hinge)

    def __post_init__(self):
        set_ = object.__setattr__
        set_(self, "thickness_mm", positive_length("hinge thickness", self.thickness_mm,
                                                   GeometryError))
        set_(self, "length_mm", positive_length("hinge length", self.length_mm, GeometryError))
        set_(self, "fillet_radius_mm", nonnegative_length(
            "hinge fillet radius", self.fillet_radius_mm, GeometryError))
        set_(self, "offset_mm", nonnegative_length("hinge offset", self.offset_mm,
                                                   GeometryError))

    def to_dict(self) -> dict:
        return asdict(self)

    # ------------------------------------------------------------ sizes
    def depth(self, wall_thickness_mm: float) -> float:
        """Depth of each notch from the wall face, (t - t_h)/2, mm."""
        return max(0.0, (wall_thickness_mm - self.thickness_mm) / 2.0)

    def has_notches(self, wall_thickness_mm: float) -> bool:
        return self.depth(wall_thickness_mm) > 1e-9 * wall_thickness_mm

    def fillet(self, wall_thickness_mm: float) -> float:
        """The fillet radius drawn, ``min(fillet_radius, depth)``, mm."""
        if not self.has_notches(wall_thickness_mm):
            return 0.0
        return min(self.fillet_radius_mm, self.depth(wall_thickness_mm))

    def notch_length(self, wall_thickness_mm: float) -> float:
        """Length of a notch along the wall, L_h + 2 r_f, mm."""
        return self.length_mm + 2.0 * self.fillet(wall_thickness_mm)

    def notch_end(self, wall_thickness_mm: float) -> float:
        """Distance from the node to the end of the notch, mm."""
        return self.offset_mm + self.notch_length(wall_thickness_mm)

    def neck_centre(self, wall_thickness_mm: float) -> float:
        """Distance from the node to the middle of the neck, mm."""
        return self.offset_mm + self.notch_length(wall_thickness_mm) / 2.0

    def notch_area(self, wall_thickness_mm: float) -> float:
        """Area one notch removes from the full wall, mm2: ``d (L_h + 2 r) - (2 - pi/2) r^2``."""
        if not self.has_notches(wall_thickness_mm):
            return 0.0
        r = self.fillet(wall_thickness_mm)
        return (self.depth(wall_thickness_mm) * self.notch_length(wall_thickness_mm)
                - (2.0 - math.pi / 2.0) * r * r)

    def shortest_wall(self, wall_thickness_mm: float) -> float:
        """The shortest wall that holds a hinge at each end and t/2 of full wall between, mm."""
        return 2.0 * self.notch_end(wall_thickness_mm) + wall_thickness_mm / 2.0

    # ---------------------------------------------------------- outline
    def _top(self, wall_thickness_mm: float) -> list:
        """The face y > 0 from the node (x = 0, y = t/2) to the end of the notch, in +x."""
        w = wall_thickness_mm / 2.0
        s0 = self.offset_mm
        if not self.has_notches(wall_thickness_mm):  # a "neck" of full thickness
            return [Line((0.0, w), (s0, w), "hub_top"),
                    Line((s0, w), (self.notch_end(wall_thickness_mm), w), "neck_top")]
        h, r, lh = self.thickness_mm / 2.0, self.fillet(wall_thickness_mm), self.length_mm
        s1 = s0 + lh + 2.0 * r
        return [Line((0.0, w), (s0, w), "hub_top"),
                Line((s0, w), (s0, h + r), "neck_top"),
                Arc((s0, h + r), (s0 + r, h + r), (s0 + r, h), "neck_top"),
                Line((s0 + r, h), (s0 + r + lh, h), "neck_top"),
                Arc((s0 + r + lh, h), (s0 + r + lh, h + r), (s1, h + r), "neck_top"),
                Line((s1, h + r), (s1, w), "neck_top")]

    def end_outline(self, wall_thickness_mm: float, length_mm: float) -> Outline:
        """The wall end from the node (x = 0) to the cut x = ``length_mm``, local frame.

        Boundaries: ``node`` (x = 0) and ``cut`` (x = length), each split at the
        centre-line y = 0; ``hub_top``/``hub_bottom`` (full faces between the node and
        the notch), ``neck_top``/``neck_bottom`` (the notches), ``face_top``/``face_bottom``
        (full faces from the notch to the cut).
        """
        w = wall_thickness_mm / 2.0
        end = self.notch_end(wall_thickness_mm)
        if length_mm < end - 1e-12:
            raise GeometryError(f"a wall end of {length_mm:g} mm is shorter than its hinge "
                                f"({end:.4g} mm from the node to the end of the notch)")
        top = self._top(wall_thickness_mm)
        bottom = [_mirrored_y(c) for c in top]
        curves = [*bottom,
                  Line((end, -w), (length_mm, -w), "face_bottom"),
                  Line((length_mm, -w), (length_mm, 0.0), "cut"),
                  Line((length_mm, 0.0), (length_mm, w), "cut"),
                  Line((length_mm, w), (end, w), "face_top"),
                  *(c.reversed() for c in reversed(top)),
                  Line((0.0, w), (0.0, 0.0), "node"),
                  Line((0.0, 0.0), (0.0, -w), "node")]
        return _loop(curves)

    def wall_outline(self, wall_thickness_mm: float, length_mm: float) -> Outline:
        """A wall from node (x = 0) to node (x = ``length_mm``) with a hinge at each end.

        Boundaries: ``node_start``, ``node_end`` (the wall's ends, split at y = 0),
        ``hub_*``, ``neck_*`` (both ends) and ``face_top``/``face_bottom`` between the notches.
        """
        w = wall_thickness_mm / 2.0
        end = self.notch_end(wall_thickness_mm)
        if length_mm < self.shortest_wall(wall_thickness_mm) - 1e-12:
            raise GeometryError(
                f"a wall of {length_mm:.4g} mm is too short for a hinge at each end: it needs "
                f"{self.shortest_wall(wall_thickness_mm):.4g} mm (two notch ends at "
                f"{end:.4g} mm and t/2 between)")
        start_top = self._top(wall_thickness_mm)           # from (0, w) in +x
        end_top = [c.mapped(lambda p: (length_mm - p[0], p[1]))
                   for c in start_top]                      # from (L, w) toward -x
        start_bottom = [_mirrored_y(c) for c in start_top]  # from (0, -w) in +x
        end_bottom = [_mirrored_y(c) for c in end_top]      # from (L, -w) toward -x
        curves = [*start_bottom,
                  Line((end, -w), (length_mm - end, -w), "face_bottom"),
                  *(c.reversed() for c in reversed(end_bottom)),
                  Line((length_mm, -w), (length_mm, 0.0), "node_end"),
                  Line((length_mm, 0.0), (length_mm, w), "node_end"),
                  *end_top,
                  Line((length_mm - end, w), (end, w), "face_top"),
                  *(c.reversed() for c in reversed(start_top)),
                  Line((0.0, w), (0.0, 0.0), "node_start"),
                  Line((0.0, 0.0), (0.0, -w), "node_start")]
        return _loop(curves)

    def beam_stiffness(self, wall_thickness_mm: float, youngs_modulus_mpa: float,
                       height_mm: float) -> float:
        r"""Bending stiffness of the notch as an Euler-Bernoulli beam of varying section,
        N mm / rad: :math:`k = E h / \int 12\,dx / t(x)^3` over the notch (the neck and
        its fillets; the full wall outside is taken as rigid)."""
        t = wall_thickness_mm
        r, s0, lh = self.fillet(t), self.offset_mm, self.length_mm
        compliance = 12.0 * lh / self.thickness_mm**3
        if r > 0.0:
            x = s0 + np.linspace(0.0, r, 4001)  # one fillet; the other is its mirror image
            compliance += 2.0 * _trapezoid(12.0 / self.thickness_at(t, x) ** 3, x)
        return youngs_modulus_mpa * height_mm / compliance

    def thickness_at(self, wall_thickness_mm: float, x_mm) -> np.ndarray:
        """Thickness of the wall end at distances ``x_mm`` from the node, mm."""
        x = np.asarray(x_mm, dtype=float)
        t = wall_thickness_mm
        if not self.has_notches(t):
            return np.full_like(x, t)
        r, lh, s0 = self.fillet(t), self.length_mm, self.offset_mm
        u = x - s0  # from the start of the notch
        out = np.full_like(x, t)
        inside = (u >= 0.0) & (u <= lh + 2.0 * r)
        # distance into the nearer fillet's straight-line-free zone
        v = np.where(u < r, r - u, np.where(u > r + lh, u - r - lh, 0.0))
        fillet_rise = r - np.sqrt(np.maximum(r * r - v * v, 0.0))
        out[inside] = self.thickness_mm + 2.0 * fillet_rise[inside]
        return out


def _trapezoid(y: np.ndarray, x: np.ndarray) -> float:
    return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(x)))


def _mirrored_y(curve):
    """A curve of the top face mirrored to the bottom face (y -> -y), renamed ``*_bottom``."""
    mirrored = curve.mapped(lambda p: (p[0], -p[1]))
    name = curve.name.replace("_top", "_bottom")
    if isinstance(mirrored, Line):
        return Line(mirrored.start, mirrored.end, name)
    return Arc(mirrored.start, mirrored.centre, mirrored.end, name)


# --------------------------------------------------------------- the hubs
def _clear_distance(theta: float, half_width: float, reach: float) -> float:
    """Distance along wall A from the node beyond which A's band ``|y| <= reach``
    misses the half-strip of half-width ``half_width`` around wall B.

    ``theta`` is the angle between the two walls, in (0, pi].
    """
    s, c = math.sin(theta), math.cos(theta)
    lateral = math.inf if s < 1e-12 else (half_width + reach * abs(c)) / s
    if c < 0.0:  # B points backwards: also clear once the band is behind B's end
        return min(lateral, reach * s / -c)
    return lateral


def _node_walls(nodes: np.ndarray, bonds: np.ndarray) -> list[list[tuple[int, np.ndarray]]]:
    """For each node, its walls with the unit direction leaving the node."""
    out: list[list[tuple[int, np.ndarray]]] = [[] for _ in range(len(nodes))]
    for b, (i, j) in enumerate(bonds):
        d = nodes[j] - nodes[i]
        d = d / math.hypot(d[0], d[1])
        out[i].append((b, d))
        out[j].append((b, -d))
    return out


def _free_distance(walls, bond: int, half_width: float, reach: float) -> float:
    """Distance along ``bond`` from the node past which its band of half-width
    ``reach`` is clear of the node's other walls and of the joint disk."""
    mine = next(d for b, d in walls if b == bond)
    out = max(half_width, reach)
    for b, d in walls:
        if b != bond:
            theta = math.acos(float(np.clip(mine @ d, -1.0, 1.0)))
            out = max(out, _clear_distance(theta, half_width, reach))
    return out


def hub_radii(nodes: np.ndarray, bonds: np.ndarray, wall_thickness_mm: float) -> np.ndarray:
    """Radius of the hub zone at each node, mm, shape (n_nodes,).

    The *hub* is the region of full wall where the walls of a node meet. The disk of
    this radius about the node holds it whole and crosses each of the node's walls
    where that wall is alone (the export shares these zones between two arcs).
    """
    w, t = wall_thickness_mm / 2.0, wall_thickness_mm
    radii = []
    for walls in _node_walls(np.asarray(nodes, float), np.asarray(bonds)):
        hub = max(_free_distance(walls, b, w, w) for b, _ in walls)
        radii.append(math.hypot(hub, w) + _ZONE_MARGIN * t)
    return np.asarray(radii)


def smallest_offsets(nodes: np.ndarray, bonds: np.ndarray, wall_thickness_mm: float,
                     fillet_mm: float) -> np.ndarray:
    """Smallest hinge offset at each end of each wall, mm, shape (n_bonds, 2).

    A notch starts ``_NOTCH_GAP t`` past the hub zone and where its band, out to
    ``t/2 + r_f + _OVERCUT t`` from the centre-line, misses every other wall of the node.
    """
    nodes, bonds = np.asarray(nodes, float), np.asarray(bonds)
    t, w = wall_thickness_mm, wall_thickness_mm / 2.0
    reach = w + fillet_mm + _OVERCUT * t
    zones = hub_radii(nodes, bonds, t)
    walls = _node_walls(nodes, bonds)
    return np.asarray([[max(zones[node] + _NOTCH_GAP * t,
                            _free_distance(walls[node], b, w, reach)) for node in ends]
                       for b, ends in enumerate(bonds)])
