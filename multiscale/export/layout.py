"""Print beds: does a part fit, which way round, how the ring splits into arcs, plates.

A part *fits* a bed when its outline, turned about the vertical by some angle,
lies inside the bed less a margin on each side. The angle is searched over the
directions of the outline's convex-hull edges (the minimal bounding rectangle of
a convex polygon has a side along one of them) and 90 degrees from them.

When the ring does not fit, it is cut into *arcs* of whole cells, as few as fit,
their sizes differing by at most one cell. The cut at the radial wall between
cell k-1 and cell k gives that wall to the arc that starts with cell k; the hub
zones at the wall's two nodes (disks of :attr:`HingeLayout.zone_radii`) are
shared as a lap joint: the bottom half of the height to the arc that ends there,
which carries a pin at each node, the top half to the arc that starts there,
which has the matching socket (see :mod:`multiscale.export.printable`).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

import numpy as np
from scipy.spatial import ConvexHull

from multiscale._validate import nonnegative_length, positive_length
from multiscale.errors import ParameterError
from multiscale.export.hinges import HingeLayout

__all__ = ["Bed", "Fit", "arc_outline", "fit_on_bed", "pack_plates", "smallest_box",
           "split_into_arcs", "walls_outline"]


@dataclass(frozen=True)
class Bed:
    """A printer's bed, mm; the default is the Prusa i3 MK3S of the paper (250 x 210 mm)."""

    width_mm: float = 250.0
    depth_mm: float = 210.0
    margin_mm: float = 1.0

    def __post_init__(self):
        positive_length("bed width", self.width_mm)
        positive_length("bed depth", self.depth_mm)
        nonnegative_length("bed margin", self.margin_mm)
        if 2.0 * self.margin_mm >= min(self.width_mm, self.depth_mm):
            raise ParameterError(f"bed margin {self.margin_mm:g} mm leaves no room on a "
                                 f"{self.width_mm:g} x {self.depth_mm:g} mm bed")

    @classmethod
    def parse(cls, text: str) -> Bed:
        """A bed from ``"WxH"`` in mm, e.g. ``"250x210"``."""
        match = re.fullmatch(r"\s*([0-9.eE+-]+)\s*[xX*]\s*([0-9.eE+-]+)\s*", str(text))
        try:
            if not match:
                raise ValueError
            width, depth = float(match.group(1)), float(match.group(2))
        except ValueError:
            raise ParameterError(f"bed {text!r} is not of the form WxH in mm, e.g. "
                                 "250x210") from None
        return cls(width, depth)

    @property
    def usable(self) -> tuple[float, float]:
        return self.width_mm - 2.0 * self.margin_mm, self.depth_mm - 2.0 * self.margin_mm

    def __str__(self) -> str:
        return f"{self.width_mm:g} x {self.depth_mm:g} mm"


@dataclass(frozen=True)
class Fit:
    """A turn about z (radians) after which the outline's box is ``size`` (w, d) mm,
    with ``centre`` the box's centre (in the turned frame)."""

    angle: float
    size: tuple[float, float]
    centre: tuple[float, float]

    def placement(self, bed: Bed) -> np.ndarray:
        """The (4, 4) transform that turns the part and centres it on the bed."""
        c, s = math.cos(self.angle), math.sin(self.angle)
        out = np.eye(4)
        out[:2, :2] = [[c, -s], [s, c]]
        out[0, 3] = bed.width_mm / 2.0 - self.centre[0]
        out[1, 3] = bed.depth_mm / 2.0 - self.centre[1]
        return out


def _rotated_box(points: np.ndarray, angle: float) -> tuple[tuple[float, float],
                                                             tuple[float, float]]:
    c, s = math.cos(angle), math.sin(angle)
    turned = points @ np.array([[c, s], [-s, c]])
    lo, hi = turned.min(axis=0), turned.max(axis=0)
    return (float(hi[0] - lo[0]), float(hi[1] - lo[1])), (float((lo[0] + hi[0]) / 2),
                                                          float((lo[1] + hi[1]) / 2))


def _turns(points: np.ndarray) -> list[Fit]:
    """The candidate turns of an outline (P, 2): along each hull edge and 90 degrees on."""
    points = np.asarray(points, dtype=float)
    hull = points[ConvexHull(points).vertices]
    edges = np.roll(hull, -1, axis=0) - hull
    angles = {0.0}
    for e in edges:
        a = -math.atan2(e[1], e[0])
        angles.update({a, a + math.pi / 2.0})
    return [Fit(angle, *_rotated_box(hull, angle)) for angle in sorted(angles)]


def _smallest(fits: list[Fit]) -> Fit | None:
    best = None
    for fit in fits:
        if best is None or fit.size[0] * fit.size[1] < best.size[0] * best.size[1] - 1e-9:
            best = fit
    return best


def fit_on_bed(points: np.ndarray, bed: Bed) -> Fit | None:
    """How to turn an outline (P, 2) so it fits ``bed``; None if no turn does.

    Among the turns that fit, the one with the smallest bounding box is taken.
    """
    width, depth = bed.usable
    return _smallest([f for f in _turns(points) if f.size[0] <= width and f.size[1] <= depth])


def smallest_box(points: np.ndarray) -> Fit:
    """The turn of an outline (P, 2) with the smallest bounding box, bed or not."""
    return _smallest(_turns(points))


def _dilated(points: np.ndarray, radius: float, n: int = 32) -> np.ndarray:
    a = 2.0 * np.pi * np.arange(n) / n
    ring = radius / math.cos(math.pi / n) * np.stack([np.cos(a), np.sin(a)], axis=1)
    return (points[:, None, :] + ring[None]).reshape(-1, 2)


def walls_outline(hinges: HingeLayout) -> np.ndarray:
    """Points whose convex hull holds the whole wall ring, (P, 2) mm."""
    ring = hinges.ring
    return _dilated(ring.nodes[ring.n_cells:], hinges.half_width)


def arc_outline(hinges: HingeLayout, first: int, count: int) -> np.ndarray:
    """Points whose convex hull holds the arc of ``count`` cells from cell ``first``."""
    ring = hinges.ring
    nodes = sorted({n for k in range(first, first + count)
                    for n in ring.cell_nodes[k % ring.n_cells]})
    return _dilated(ring.nodes[nodes], hinges.half_width)


def split_into_arcs(hinges: HingeLayout, bed: Bed) -> list[tuple[int, int]]:
    """The fewest arcs of whole cells that each fit ``bed``: (first cell, cells) each.

    Raises
    ------
    ParameterError
        if not even one cell fits the bed.
    """
    ring = hinges.ring
    n = ring.n_cells
    one = fit_on_bed(arc_outline(hinges, 0, 1), bed)
    if one is None:
        size, _ = _rotated_box(arc_outline(hinges, 0, 1), 0.0)
        raise ParameterError(
            f"the bed {bed} is smaller than one cell of the ring (about {size[0]:.0f} x "
            f"{size[1]:.0f} mm with its walls): no split into arcs can be printed on it; "
            "give a larger --bed")
    for arcs in range(2, n + 1):
        sizes = [n // arcs + (1 if k < n % arcs else 0) for k in range(arcs)]
        if fit_on_bed(arc_outline(hinges, 0, max(sizes)), bed) is not None:
            firsts = np.concatenate([[0], np.cumsum(sizes)[:-1]])
            return [(int(f), int(s)) for f, s in zip(firsts, sizes, strict=True)]
    return [(k, 1) for k in range(n)]  # pragma: no cover - one cell fits, so n arcs do


def pack_plates(sizes: list[tuple[float, float]], bed: Bed,
                gap_mm: float = 3.0) -> list[list[tuple[int, float, float]]]:
    """Shelf-pack boxes (w, d) mm onto as many beds as needed.

    Returns, per plate, ``(item, x, y)`` with (x, y) the centre of the item's box on
    the bed. Items are placed tallest first, in rows from the front-left corner.

    Raises
    ------
    ParameterError
        if an item is larger than the bed.
    """
    width, depth = bed.usable
    order = sorted(range(len(sizes)), key=lambda i: (-sizes[i][1], -sizes[i][0], i))
    plates: list[list[tuple[int, float, float]]] = []
    x = y = row = 0.0
    for i in order:
        w, d = sizes[i]
        if w > width + 1e-9 or d > depth + 1e-9:
            raise ParameterError(f"a part of {w:.1f} x {d:.1f} mm does not fit the bed {bed}")
        if plates and x + w > width + 1e-9:
            x, y, row = 0.0, y + row + gap_mm, 0.0
        if not plates or y + d > depth + 1e-9:
            plates.append([])
            x = y = row = 0.0
        plates[-1].append((i, bed.margin_mm + x + w / 2.0, bed.margin_mm + y + d / 2.0))
        x += w + gap_mm
        row = max(row, d)
    return plates
