"""Where the flexure hinges sit on the walls, and the wall footprint's exact area.

The *wall footprint* of a ring is a plane region (mm), the walls seen from above:
the union of every wall's outline (:meth:`multiscale.geometry.Ring.wall_outline`:
the wall from node to node, ``t`` thick, with the ring's :class:`~multiscale.geometry.Hinge`
at each end: a notch on each face cuts it to the neck ``t_h`` over ``L_h``, its inner
corners rounded to ``r_f``, starting ``offset`` from the node) and of a disk of
radius ``t/2`` at every node that fills the joints. The FEM meshes draw the same
outline (:mod:`multiscale.fem.meshing`).

The offset clears the *hub* (the rigid region where the walls of a node meet)
and the hub zone used to split the ring into arcs (:mod:`multiscale.export.layout`),
so no notch touches another wall.

Area in closed form (no polygon booleans): the thick walls are the outer wall's
polygon dilated by ``t/2`` (Steiner: ``A + P t/2 + pi t^2/4``) minus every cell's
free region and the cavity's polygon shrunk by ``t/2``; each notch removes
``d (L_h + 2 r_f) - (2 - pi/2) r_f^2`` with ``d = (t - t_h)/2`` its depth.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from multiscale.geometry import Hinge, Ring
from multiscale.geometry.polygon import ConvexPolygon, polygon_area

__all__ = ["HingeLayout"]


@dataclass(frozen=True)
class HingeLayout:
    """The hinges of a ring's walls as printed (see the module docstring).

    Parameters
    ----------
    ring : Ring
        The geometry the DEM and FEM use; its :attr:`~multiscale.geometry.Ring.hinge`
        is drawn at both ends of every wall.

    Raises
    ------
    GeometryError
        if a wall is too short for its two hinges.
    """

    ring: Ring

    def __post_init__(self):
        self.ring.check_hinges_fit()

    # ---------------------------------------------------------------- sizes
    @property
    def hinge(self) -> Hinge:
        return self.ring.hinge

    @property
    def half_width(self) -> float:
        return self.ring.wall_thickness / 2.0

    @property
    def depth(self) -> float:
        """Depth of a notch from the wall face, mm: (t - t_h) / 2."""
        return self.hinge.depth(self.ring.wall_thickness)

    @property
    def has_notches(self) -> bool:
        return self.hinge.has_notches(self.ring.wall_thickness)

    @property
    def fillet(self) -> float:
        """The fillet radius drawn, mm: ``min(fillet_radius, depth)``."""
        return self.hinge.fillet(self.ring.wall_thickness)

    @property
    def notch_length(self) -> float:
        """Length of a notch along its wall, mm: L_h + 2 r_f."""
        return self.hinge.notch_length(self.ring.wall_thickness)

    @property
    def notch_area(self) -> float:
        """Area that one notch removes from the thick wall, mm2."""
        return self.hinge.notch_area(self.ring.wall_thickness)

    @property
    def n_notches(self) -> int:
        return 4 * self.ring.n_bonds if self.has_notches else 0

    # ------------------------------------------------------------ positions
    @property
    def zone_radii(self) -> np.ndarray:
        """Radius of the hub zone at each node, mm, shape (n_nodes,)
        (:attr:`multiscale.geometry.Ring.hub_radii`); a split of the ring into arcs
        shares these zones between two arcs (a lap joint)."""
        return self.ring.hub_radii

    @property
    def notch_starts(self) -> np.ndarray:
        """Distance from the node to the start of the notch at each wall end, mm,
        shape (n_bonds, 2): the hinge's offset everywhere."""
        return np.full((self.ring.n_bonds, 2), self.hinge.offset_mm)

    def neck_centres(self) -> np.ndarray:
        """Centre of each neck: rows (bond, end, x, y) with end 0 or 1; shape (2 n_bonds, 4)."""
        ring = self.ring
        s = self.hinge.neck_centre(ring.wall_thickness)
        rows = []
        for b, (i, j) in enumerate(ring.bonds):
            d = (ring.nodes[j] - ring.nodes[i]) / ring.bond_lengths[b]
            for end, node, sign in ((0, i, 1.0), (1, j, -1.0)):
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
        dilated = polygon_area(outer) + perimeter * w + np.pi * w * w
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
