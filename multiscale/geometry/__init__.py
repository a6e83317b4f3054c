"""Geometry of the ring and its cells: immutable value objects, pure numpy."""

from multiscale.geometry.polygon import Cell, ConvexPolygon, polygon_area
from multiscale.geometry.rigidity import rigidity_matrix, zero_mode_count
from multiscale.geometry.ring import BOND_KINDS, Ring

__all__ = [
    "BOND_KINDS",
    "Cell",
    "ConvexPolygon",
    "Ring",
    "polygon_area",
    "rigidity_matrix",
    "zero_mode_count",
]
