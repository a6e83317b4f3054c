"""Where the flexure hinges sit on the walls, and the wall footprint's exact area.

The *wall footprint* of a ring is a plane region (mm), the walls seen from above:

1. the *thick walls*: every point within ``t/2`` of a wall centre-line segment
   (each bond a rectangle of width ``t`` from node to node, with a disk of
   radius ``t/2`` at every node that fills the joints);
2. minus two *notches* at each end of every bond, one on each side, that cut
   the wall down to the hinge thickness ``t_h``: a notch spans
   ``s in [s_m, s_m + L_h + 2 r_f]`` along the bond (``s`` from the node) and
   ``t_h/2 <= |y| <= t/2`` across it, with its two inner corners rounded to the
   fillet radius ``r_f``. The neck is therefore exactly ``t_h`` thick over
   ``s in [s_m + r_f, s_m + r_f + L_h]`` (length ``L_h``) and widens to ``t``
   through a fillet of radius ``r_f`` at each end.

``s_m`` is chosen per bond end so that the notch touches no other wall at the
node (the *hub*, the rigid region where the walls meet, stays whole) and lies
outside the hub zone used to split the ring into arcs (:mod:`multiscale.export.layout`).

Area in closed form (no polygon booleans): the thick walls are the outer wall's
polygon dilated by ``t/2`` (Steiner: ``A + P t/2 + pi t^2/4``) minus every cell's
free region and the cavity's polygon shrunk by ``t/2``; each notch removes
``d (L_h + 2 r_f) - 2 (1 - pi/4) r_f^2`` with ``d = (t - t_h)/2`` its depth.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from multiscale._validate import nonnegative_length
from multiscale.errors import GeometryError
from multiscale.geometry import Ring
from multiscale.geometry.polygon import ConvexPolygon, polygon_area

__all__ = ["HingeLayout"]

#: Notches reach this far past the wall face (times t) so the cut is clean.
_OVERCUT = 0.05
#: Margin (times t) between the hub zone and a notch, and the zone past the hub.
_ZONE_MARGIN = 0.1
_NOTCH_GAP = 0.25


def _clear_distance(theta: float, half_width: float, reach: float) -> float:
    """Distance along bond A from the node beyond which A's band ``|y| <= reach``
    misses the half-strip of half-width ``half_width`` around bond B.

    ``theta`` is the angle between the two bonds (0, pi].
    """
    s, c = math.sin(theta), math.cos(theta)
    lateral = math.inf if s < 1e-12 else (half_width + reach * abs(c)) / s
    if c < 0.0:  # B points backwards: also clear once the band is behind B's end
        return min(lateral, reach * s / -c)
    return lateral


@dataclass(frozen=True)
class HingeLayout:
    """The hinge notches of a ring's walls (see the module docstring for the footprint).

    Parameters
    ----------
    ring : Ring
        The geometry the DEM and FEM use.
    fillet_radius : float
        Radius of the fillets at the neck's ends, mm (capped at the notch depth).
    """

    ring: Ring
    fillet_radius: float = 0.5

    def __post_init__(self):
        nonnegative_length("fillet_radius", self.fillet_radius, GeometryError)
        ring = self.ring
        ends = self.notch_starts
        for b, (length, (s_i, s_j)) in enumerate(zip(ring.bond_lengths, ends, strict=True)):
            used = s_i + s_j + 2.0 * self.notch_length
            if self.has_notches and used + 0.5 * ring.wall_thickness > length:
                room = (length - s_i - s_j - 0.5 * ring.wall_thickness) / 2.0 - 2.0 * self.fillet
                raise GeometryError(
                    f"hinge_length {ring.hinge_length:g} mm is too long to print: wall {b} "
                    f"({length:.4g} mm) needs a hub, a neck and its fillets at each end "
                    f"(use hinge_length < {max(room, 0.0):.3g} mm)")

    # ---------------------------------------------------------------- sizes
    @property
    def half_width(self) -> float:
        return self.ring.wall_thickness / 2.0

    @property
    def depth(self) -> float:
        """Depth of a notch from the wall face, mm: (t - t_h) / 2."""
        return (self.ring.wall_thickness - self.ring.hinge_thickness) / 2.0

    @property
    def has_notches(self) -> bool:
        return self.depth > 1e-9 * self.ring.wall_thickness

    @property
    def fillet(self) -> float:
        """The fillet radius used, mm: ``min(fillet_radius, depth)``."""
        return min(float(self.fillet_radius), self.depth) if self.has_notches else 0.0

    @property
    def notch_length(self) -> float:
        """Length of a notch along its bond, mm: L_h + 2 r_f."""
        return self.ring.hinge_length + 2.0 * self.fillet

    @property
    def notch_reach(self) -> float:
        """How far the notch shape reaches from the bond's centre-line, mm."""
        return self.half_width + self.fillet + _OVERCUT * self.ring.wall_thickness

    @property
    def notch_area(self) -> float:
        """Area that one notch removes from the thick wall, mm2."""
        if not self.has_notches:
            return 0.0
        r = self.fillet
        return self.depth * self.notch_length - 2.0 * (1.0 - math.pi / 4.0) * r * r

    @property
    def n_notches(self) -> int:
        return 4 * self.ring.n_bonds if self.has_notches else 0

    # ------------------------------------------------------------ positions
    @cached_property
    def _node_bonds(self) -> list[list[tuple[int, np.ndarray]]]:
        """For each node, its bonds with the unit direction leaving the node."""
        ring = self.ring
        out: list[list[tuple[int, np.ndarray]]] = [[] for _ in range(ring.n_nodes)]
        for b, (i, j) in enumerate(ring.bonds):
            d = (ring.nodes[j] - ring.nodes[i]) / ring.bond_lengths[b]
            out[i].append((b, d))
            out[j].append((b, -d))
        return out

    def _free_distance(self, node: int, bond: int, reach: float) -> float:
        """Distance along ``bond`` from ``node`` past which its band of half-width
        ``reach`` is clear of the node's other walls and of the joint disk."""
        w = self.half_width
        mine = next(d for b, d in self._node_bonds[node] if b == bond)
        out = max(w, reach)
        for b, d in self._node_bonds[node]:
            if b != bond:
                theta = math.acos(float(np.clip(mine @ d, -1.0, 1.0)))
                out = max(out, _clear_distance(theta, w, reach))
        return out

    @cached_property
    def zone_radii(self) -> np.ndarray:
        """Radius of the hub zone at each node, mm, shape (n_nodes,).

        The disk of this radius about a node holds the whole hub and crosses each
        of the node's walls where that wall is alone; a split of the ring into arcs
        shares these zones between two arcs (a lap joint).
        """
        w, t = self.half_width, self.ring.wall_thickness
        radii = []
        for node, bonds in enumerate(self._node_bonds):
            hub = max(self._free_distance(node, b, w) for b, _ in bonds)
            radii.append(math.hypot(hub, w) + _ZONE_MARGIN * t)
        return np.asarray(radii)

    @cached_property
    def notch_starts(self) -> np.ndarray:
        """``s_m`` at the first and the second node of each bond, mm, shape (n_bonds, 2)."""
        t = self.ring.wall_thickness
        rows = []
        for b, ends in enumerate(self.ring.bonds):
            row = []
            for node in ends:
                row.append(max(self.zone_radii[node] + _NOTCH_GAP * t,
                               self._free_distance(int(node), b, self.notch_reach)))
            rows.append(row)
        return np.asarray(rows)

    def neck_centres(self) -> np.ndarray:
        """Centre of each neck: rows (bond, end, x, y) with end 0 or 1; shape (2 n_bonds, 4)."""
        ring = self.ring
        rows = []
        for b, (i, j) in enumerate(ring.bonds):
            d = (ring.nodes[j] - ring.nodes[i]) / ring.bond_lengths[b]
            for end, node, sign in ((0, i, 1.0), (1, j, -1.0)):
                s = self.notch_starts[b, end] + self.notch_length / 2.0
                x, y = ring.nodes[node] + sign * s * d
                rows.append((b, end, x, y))
        return np.asarray(rows)

    # ---------------------------------------------------------------- areas
    @cached_property
    def thick_wall_area(self) -> float:
        """Area of the thick walls (no notches), mm2, in closed form."""
        ring, w = self.ring, self.half_width
        outer = ring.nodes[ring.n_cells:]
        perimeter = float(np.sum(np.linalg.norm(np.roll(outer, -1, axis=0) - outer, axis=1)))
        dilated = polygon_area(outer) + perimeter * w + math.pi * w * w
        cavity = ConvexPolygon.from_vertices(ring.nodes[: ring.n_cells]).shrunk(w).area
        return dilated - cavity - sum(cell.free_area for cell in ring.cells)

    @property
    def footprint_area(self) -> float:
        """Area of the wall footprint (thick walls minus the notches), mm2."""
        return self.thick_wall_area - self.n_notches * self.notch_area

    @property
    def wall_volume(self) -> float:
        """Expected volume of the wall ring: footprint area times height, mm3."""
        return self.footprint_area * self.ring.height
