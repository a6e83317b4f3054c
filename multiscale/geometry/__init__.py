"""Geometry of the ring, its cells and its hinges: immutable value objects, pure numpy."""

from multiscale.geometry.hinge import DISK_CLEARANCE_MM, Hinge, Outline
from multiscale.geometry.polygon import Cell, ConvexPolygon, polygon_area
from multiscale.geometry.rigidity import rigidity_matrix, zero_mode_count
from multiscale.geometry.ring import BOND_KINDS, Ring, default_hinge

__all__ = [
    "DISK_CLEARANCE_MM",
    "BOND_KINDS",
    "Cell",
    "ConvexPolygon",
    "Hinge",
    "Outline",
    "Ring",
    "default_hinge",
    "polygon_area",
    "rigidity_matrix",
    "zero_mode_count",
]
