"""The tessellated ring: nodes, wall bonds, cells and joints (DESIGN.md section 2).

Numbering
---------
Inner nodes ``0 .. n-1`` sit on the circle of radius ``inner_radius`` at angles
``2 pi k / n``; outer nodes ``n .. n + n m - 1`` on the circle of radius
``outer_radius`` at angles ``2 pi j / (n m)`` (with 3 outer segments the two joints
of each cell can be moved: ``joint_spacing``, ``joint_offset``, :mod:`.shape`). Bonds
are listed inner chords first (``k -> k+1``), then outer chords (``j -> j+1``), then
radial walls (inner node ``k`` to outer node ``n + m k``). Cell ``k`` lies between the radial
walls ``k`` and ``k+1``; its node loop (:attr:`Ring.cell_nodes`) is
counter-clockwise and is also the vertex order of its polygon.
"""

from __future__ import annotations

import functools
import math
from dataclasses import asdict, dataclass
from functools import cached_property

import numpy as np

from multiscale._validate import (
    dataclass_from_mapping,
    finite_number,
    integer_at_least,
    nonnegative_length,
    positive_length,
)
from multiscale.errors import GeometryError
from multiscale.geometry.hinge import Hinge, Outline, hub_radii, smallest_offsets
from multiscale.geometry.polygon import Cell, ConvexPolygon, polygon_area
from multiscale.geometry.rigidity import rigidity_matrix, zero_mode_count
from multiscale.geometry.shape import outer_nodes

__all__ = ["BOND_KINDS", "Ring", "default_hinge"]

#: Names of the bond kinds, indexed by :attr:`Ring.bond_kinds`.
BOND_KINDS = ("inner", "outer", "radial")

_MAX_LENGTH_MM = 1.0e6


def _readonly(array):
    array = np.asarray(array)
    array.flags.writeable = False
    return array


@dataclass(frozen=True)
class Ring:
    """A ring of ``n_cells`` closed cells with hinged PLA walls; lengths in mm.

    Parameters
    ----------
    n_cells : int
        Number of cells (>= 3).
    inner_radius, outer_radius : float
        Radii of the circles through the inner and the outer nodes of the wall
        centre-lines, mm.
    outer_segments : int
        Chords per cell on the outer wall (>= 1).
    wall_thickness : float
        Wall thickness t, mm.
    height : float
        Height of walls and disks (out of plane), mm.
    hinge_thickness, hinge_length : float
        Neck of the flexure hinge at each end of every wall, mm (FEM and printing).
    hinge_fillet_radius : float
        Radius of the neck's fillets, mm (capped at the notch depth).
    hinge_offset : float or None
        Distance from the node to the start of each notch, mm; None: the smallest
        that keeps every notch clear of the hub at every node (rounded up to 1 um).
        The four make :attr:`hinge`, the one outline the FEM meshes and prints.
    joint_spacing : float or None
        With 3 outer segments: the middle outer element's share of the cell's angle,
        in (0, 1) (:mod:`multiscale.geometry.shape`); None: equal angles (1/3).
    joint_offset : float
        With 3 outer segments: the two joints' radius minus ``outer_radius``, mm
        (0: the outer wall on a circle). Non-default joints are recorded in
        :meth:`parameters`; the defaults leave every node as before, bit for bit.

    Raises
    ------
    GeometryError
        for a value out of range; the message gives the value and the valid range.
    """

    n_cells: int = 16
    inner_radius: float = 102.46
    outer_radius: float = 147.81
    outer_segments: int = 3
    wall_thickness: float = 2.0
    height: float = 10.0
    hinge_thickness: float = 0.6
    hinge_length: float = 3.0
    hinge_fillet_radius: float = 0.5
    hinge_offset: float | None = None
    joint_spacing: float | None = None
    joint_offset: float = 0.0

    def __post_init__(self):
        set_ = object.__setattr__
        set_(self, "n_cells", integer_at_least("n_cells", self.n_cells, 3, GeometryError))
        set_(self, "outer_segments",
             integer_at_least("outer_segments", self.outer_segments, 1, GeometryError))
        for name in ("inner_radius", "outer_radius", "wall_thickness", "height",
                     "hinge_thickness", "hinge_length"):
            value = positive_length(name, getattr(self, name), GeometryError)
            if value > _MAX_LENGTH_MM:
                raise GeometryError(
                    f"{name} = {value:g} mm is beyond the supported {_MAX_LENGTH_MM:g} mm"
                )
            set_(self, name, value)
        set_(self, "hinge_fillet_radius", nonnegative_length(
            "hinge_fillet_radius", self.hinge_fillet_radius, GeometryError))
        if self.hinge_offset is not None:
            set_(self, "hinge_offset", nonnegative_length("hinge_offset", self.hinge_offset,
                                                          GeometryError))
        if self.n_cells * self.outer_segments > 100_000:
            raise GeometryError(
                f"n_cells * outer_segments = {self.n_cells * self.outer_segments} nodes on the "
                "outer wall is beyond the supported 100000"
            )
        if self.inner_radius >= self.outer_radius:
            raise GeometryError(
                f"inner_radius {self.inner_radius:g} mm must be smaller than outer_radius "
                f"{self.outer_radius:g} mm"
            )
        self._check_joints()
        if self.hinge_thickness > self.wall_thickness:
            raise GeometryError(
                f"hinge_thickness {self.hinge_thickness:g} mm is thicker than the wall "
                f"({self.wall_thickness:g} mm); use hinge_thickness <= wall_thickness"
            )
        # Building the cells validates convexity and the wall thickness.
        try:
            self.cells  # noqa: B018
        except GeometryError as exc:
            raise GeometryError(f"cell 0 of the ring: {exc}") from None
        self._check_walls_leave_room()
        self._check_hinges()

    @property
    def _default_joints(self) -> bool:
        return self.joint_spacing is None and self.joint_offset == 0.0

    def _check_joints(self) -> None:
        set_ = object.__setattr__
        set_(self, "joint_offset", finite_number("joint_offset", self.joint_offset,
                                                 GeometryError))
        if self.joint_spacing is not None:
            s = finite_number("joint_spacing", self.joint_spacing, GeometryError)
            if not 0.0 < s < 1.0:
                raise GeometryError(f"joint_spacing must lie in (0, 1) (the middle outer "
                                    f"element's share of the cell's angle), got {s!r}")
            set_(self, "joint_spacing", s)
        if not self._default_joints and self.outer_segments != 3:
            raise GeometryError(
                f"joint_spacing and joint_offset place the two joints of a 3-element outer "
                f"wall; with outer_segments = {self.outer_segments} leave them unset")
        if self.outer_radius + min(self.joint_offset, 0.0) <= self.inner_radius:
            raise GeometryError(
                f"joint_offset {self.joint_offset:g} mm puts the joints inside the inner "
                f"radius {self.inner_radius:g} mm (use joint_offset > "
                f"{self.inner_radius - self.outer_radius:g} mm)")

    def _check_walls_leave_room(self) -> None:
        """A cell's free region must be larger than the part of the cell its walls take."""
        cell = self.cell
        walls = cell.centerline.area - cell.free_area
        if cell.free_area > walls:
            return
        lo, hi = 0.0, self.wall_thickness  # the thickest wall that leaves room
        for _ in range(40):
            mid = 0.5 * (lo + hi)
            trial = Cell(cell.centerline, mid)
            lo, hi = (mid, hi) if trial.free_area > cell.centerline.area - trial.free_area \
                else (lo, mid)
        raise GeometryError(
            f"wall_thickness {self.wall_thickness:g} mm makes the cells smaller than their "
            f"walls: a cell's free region is {cell.free_area:.4g} mm2 and its walls take "
            f"{walls:.4g} mm2 (use wall_thickness < {lo:.4g} mm)")

    def _check_hinges(self) -> None:
        shortest = float(np.min(self.bond_lengths))
        if 2.0 * self.hinge_length >= shortest:
            raise GeometryError(
                f"hinge_length {self.hinge_length:g} mm is too long: the shortest wall is "
                f"{shortest:.4g} mm and carries a hinge at each end (use hinge_length < "
                f"{shortest / 2.0:.4g} mm)")
        if self.hinge_offset is not None:
            least = float(np.max(self._smallest_offsets))
            if self.hinge_offset < least - 1e-9:
                raise GeometryError(
                    f"hinge_offset {self.hinge_offset:g} mm puts a notch inside the hub where "
                    f"the walls meet (use hinge_offset >= {least:.4g} mm, or leave it unset)")

    def check_hinges_fit(self) -> None:
        """Raise unless every wall holds its two hinges as drawn (FEM meshes, prints).

        Each wall needs, from each node, the hinge's offset, the neck and its two fillets,
        and t/2 of full wall between the two notches.
        """
        hinge, t = self.hinge, self.wall_thickness
        lengths = self.bond_lengths
        b = int(np.argmin(lengths))
        if hinge.shortest_wall(t) > lengths[b] + 1e-12:
            room = (lengths[b] - t / 2.0) / 2.0 - hinge.offset_mm - 2.0 * hinge.fillet(t)
            raise GeometryError(
                f"hinge_length {self.hinge_length:g} mm is too long to draw: wall {b} "
                f"({lengths[b]:.4g} mm) carries at each end the hinge's offset "
                f"{hinge.offset_mm:.4g} mm from the node, the neck and its fillets, with t/2 of "
                f"full wall between (use hinge_length < {max(room, 0.0):.3g} mm)")

    # ------------------------------------------------------------ construction
    @classmethod
    def from_mapping(cls, values: dict) -> Ring:
        """A ring from a mapping of parameter names to values; unknown names raise."""
        return dataclass_from_mapping(cls, values, "ring", GeometryError, noun="ring parameter")

    def parameters(self) -> dict:
        """The constructor's parameters as a plain dict (for records and files).

        The joints appear only when they are not the default (equal angles on the outer
        circle), so the records of a default ring are what they were before joints existed.
        """
        values = asdict(self)
        if self._default_joints:
            del values["joint_spacing"], values["joint_offset"]
        return values

    # ------------------------------------------------------------------- hinges
    @cached_property
    def _smallest_offsets(self) -> np.ndarray:
        drawn = Hinge(self.hinge_thickness, self.hinge_length, self.hinge_fillet_radius, 0.0)
        return smallest_offsets(self.nodes, self.bonds, self.wall_thickness,
                                drawn.fillet(self.wall_thickness))

    @cached_property
    def hinge(self) -> Hinge:
        """The flexure hinge at each end of every wall (:mod:`multiscale.geometry.hinge`)."""
        offset = self.hinge_offset
        if offset is None:
            least = float(np.max(self._smallest_offsets))
            if not np.isfinite(least):  # pragma: no cover - walls of a convex cell never align
                raise GeometryError("two walls meet at too small an angle for a hinge to "
                                    "clear the hub; use thinner walls")
            offset = math.ceil(least * 1e3 - 1e-6) / 1e3
        return Hinge(self.hinge_thickness, self.hinge_length, self.hinge_fillet_radius, offset)

    @cached_property
    def hub_radii(self) -> np.ndarray:
        """Radius of the hub zone at each node, mm, shape (n_nodes,)."""
        return _readonly(hub_radii(self.nodes, self.bonds, self.wall_thickness))

    def wall_outline(self, bond: int) -> Outline:
        """The outline of wall ``bond`` with its two hinges, in the ring's frame, mm."""
        i, j = self.bonds[bond]
        local = self.hinge.wall_outline(self.wall_thickness, float(self.bond_lengths[bond]))
        return local.placed(self.nodes[i], self.nodes[j])

    def hinge_outline(self, bond: int, end: int, length_mm: float | None = None) -> Outline:
        """The outline of one end (0: first node, 1: second) of wall ``bond``, placed on it.

        From the node to ``length_mm`` along the wall (default: the end of the notch).
        """
        nodes = self.bonds[bond] if end == 0 else self.bonds[bond][::-1]
        t = self.wall_thickness
        length = self.hinge.notch_end(t) if length_mm is None else float(length_mm)
        return self.hinge.end_outline(t, length).placed(self.nodes[nodes[0]],
                                                        self.nodes[nodes[1]])

    # ----------------------------------------------------------------- topology
    @property
    def n_nodes(self) -> int:
        return self.n_cells * (1 + self.outer_segments)

    @property
    def n_bonds(self) -> int:
        return self.n_cells * (2 + self.outer_segments)

    def inner_node(self, k: int) -> int:
        """Index of inner node ``k`` (mod n_cells)."""
        return k % self.n_cells

    def outer_node(self, j: int) -> int:
        """Index of outer node ``j`` (mod n_cells * outer_segments)."""
        return self.n_cells + j % (self.n_cells * self.outer_segments)

    @cached_property
    def nodes(self) -> np.ndarray:
        """Node positions of the wall centre-lines, shape (n_nodes, 2), mm."""
        n, m = self.n_cells, self.outer_segments
        a_in = 2.0 * np.pi * np.arange(n) / n
        inner = self.inner_radius * np.stack([np.cos(a_in), np.sin(a_in)], axis=1)
        if self._default_joints:
            a_out = 2.0 * np.pi * np.arange(n * m) / (n * m)
            outer = self.outer_radius * np.stack([np.cos(a_out), np.sin(a_out)], axis=1)
        else:
            spacing = 1.0 / 3.0 if self.joint_spacing is None else self.joint_spacing
            outer = outer_nodes(n, self.outer_radius, spacing, self.joint_offset)
        return _readonly(np.vstack([inner, outer]))

    @cached_property
    def bonds(self) -> np.ndarray:
        """Node pairs of the walls, shape (n_bonds, 2), int."""
        n, m = self.n_cells, self.outer_segments
        k = np.arange(n)
        j = np.arange(n * m)
        inner = np.stack([k, (k + 1) % n], axis=1)
        outer = np.stack([n + j, n + (j + 1) % (n * m)], axis=1)
        radial = np.stack([k, n + m * k], axis=1)
        return _readonly(np.vstack([inner, outer, radial]))

    @cached_property
    def bond_kinds(self) -> np.ndarray:
        """Kind of each bond, an index into :data:`BOND_KINDS`, shape (n_bonds,)."""
        n, m = self.n_cells, self.outer_segments
        return _readonly(np.repeat([0, 1, 2], [n, n * m, n]))

    @cached_property
    def bond_lengths(self) -> np.ndarray:
        """Rest length of each bond, shape (n_bonds,), mm."""
        d = self.nodes[self.bonds[:, 1]] - self.nodes[self.bonds[:, 0]]
        return _readonly(np.hypot(d[:, 0], d[:, 1]))

    def inner_bond(self, k: int) -> int:
        """Index of the inner chord of cell ``k``."""
        return k % self.n_cells

    def outer_bond(self, j: int) -> int:
        """Index of outer chord ``j`` (from outer node j to j+1)."""
        return self.n_cells + j % (self.n_cells * self.outer_segments)

    def radial_bond(self, k: int) -> int:
        """Index of radial wall ``k`` (from inner node k outward)."""
        return self.n_cells * (1 + self.outer_segments) + k % self.n_cells

    @cached_property
    def cell_nodes(self) -> tuple[tuple[int, ...], ...]:
        """Node loop of each cell, counter-clockwise.

        Inner node k, then the outer wall from outer node ``m k`` to ``m (k + 1)``,
        then inner node k + 1.
        """
        n, m = self.n_cells, self.outer_segments
        return tuple(
            (self.inner_node(k), *(self.outer_node(m * k + i) for i in range(m + 1)),
             self.inner_node(k + 1))
            for k in range(n)
        )

    @cached_property
    def cell_bonds(self) -> tuple[tuple[int, ...], ...]:
        """Bond of each edge of each cell's loop, in loop order (edge i from node i to i+1).

        Radial wall k, the outer chords, radial wall k + 1, the inner chord.
        """
        n, m = self.n_cells, self.outer_segments
        return tuple(
            (self.radial_bond(k), *(self.outer_bond(m * k + i) for i in range(m)),
             self.radial_bond(k + 1), self.inner_bond(k))
            for k in range(n)
        )

    def middle_outer_bond(self, k: int) -> int:
        """The cell's "straight outer wall element": the middle outer chord (odd counts)."""
        return self.outer_bond(self.outer_segments * k + self.outer_segments // 2)

    @cached_property
    def joints(self) -> np.ndarray:
        """Every corner of every cell: rows ``(cell, node, previous node, next node)``.

        A rotational spring or a flexure hinge acts on each corner's angle.
        Shape (n_cells * (outer_segments + 3), 4), int.
        """
        rows = []
        for k, loop in enumerate(self.cell_nodes):
            v = len(loop)
            for i in range(v):
                rows.append((k, loop[i], loop[i - 1], loop[(i + 1) % v]))
        return _readonly(np.array(rows, dtype=np.int64))

    # ----------------------------------------------------------------- geometry
    @cached_property
    def cells(self) -> tuple[Cell, ...]:
        """Each cell as a :class:`Cell` (centre-line polygon plus wall thickness)."""
        out = []
        for k, loop in enumerate(self.cell_nodes):
            polygon = ConvexPolygon.from_vertices(self.nodes[list(loop)], name=f"cell {k}")
            out.append(Cell(polygon, self.wall_thickness))
        return tuple(out)

    @property
    def cell(self) -> Cell:
        """Cell 0 (all cells are congruent)."""
        return self.cells[0]

    @property
    def cell_free_area(self) -> float:
        """Free area of one cell, mm2."""
        return self.cell.free_area

    @property
    def largest_disk_diameter(self) -> float:
        """Diameter of the largest disk that fits one cell, mm."""
        return self.cell.largest_disk_diameter

    def packing_fraction(self, diameters) -> float:
        """Packing fraction of disks of the given diameters (mm) in one cell.

        Raises
        ------
        GeometryError
            if a disk is larger than the largest that fits the cell, or the disks'
            area exceeds the free area (phi > 1).
        """
        d = np.atleast_1d(np.asarray(diameters, dtype=float))
        largest = self.largest_disk_diameter
        if d.size and float(d.max()) > largest * (1.0 + 1e-9):
            raise GeometryError(
                f"a disk of {float(d.max()):g} mm does not fit a cell of this ring: the largest "
                f"is {largest:.4g} mm")
        phi = self.cell.packing_fraction(d)
        if phi > 1.0:
            raise GeometryError(
                f"disks of {', '.join(f'{x:g}' for x in d)} mm fill {phi:.3f} of a cell's free "
                f"area ({self.cell_free_area:.4g} mm2): more than the cell holds (phi > 1)")
        return phi

    def fits(self, diameter_mm: float) -> bool:
        """Whether one disk of this diameter (mm) fits a cell."""
        return float(diameter_mm) <= self.largest_disk_diameter * (1.0 + 1e-9)

    @property
    def cavity_area(self) -> float:
        """Area enclosed by the inner wall's centre-line, mm2."""
        return polygon_area(self.nodes[: self.n_cells])

    @property
    def outer_area(self) -> float:
        """Area enclosed by the outer wall's centre-line, mm2."""
        return polygon_area(self.nodes[self.n_cells :])

    # ----------------------------------------------------------------- rigidity
    @cached_property
    def rigidity_matrix(self) -> np.ndarray:
        """Rigidity (compatibility) matrix of the pin-jointed bar network, (n_bonds, 2 n_nodes)."""
        return _readonly(rigidity_matrix(self.nodes, self.bonds))

    @cached_property
    def zero_modes(self) -> int:
        """Number of zero modes, 2 N - rank of the rigidity matrix (includes 3 trivial)."""
        return zero_mode_count(self.rigidity_matrix)

    @property
    def states_of_self_stress(self) -> int:
        """Bond tensions in equilibrium without load: n_bonds - rank (Maxwell-Calladine).

        ``zero_modes - states_of_self_stress = 2 n_nodes - n_bonds`` always. With one
        outer segment per cell the radial walls are perpendicular to a counter-rotation
        of the inner and outer polygons, which gives one state of self-stress.
        """
        return self.n_bonds - (2 * self.n_nodes - self.zero_modes)

    @property
    def nontrivial_zero_modes(self) -> int:
        """Floppy modes that are not rigid-body motions (zero modes - 3)."""
        return self.zero_modes - 3

    # ------------------------------------------------------------------ summary
    def summary(self, diameters_mm=(44.0, 44.5, 45.0)) -> dict:
        """The ring's counts and one cell's measures, as plain data (JSON-ready)."""
        return {
            "parameters": self.parameters(),
            "n_nodes": self.n_nodes,
            "n_bonds": self.n_bonds,
            "n_joints": int(len(self.joints)),
            "zero_modes": self.zero_modes,
            "nontrivial_zero_modes": self.nontrivial_zero_modes,
            "maxwell_zero_modes": 2 * self.n_nodes - self.n_bonds,
            "states_of_self_stress": self.states_of_self_stress,
            "cell_area_mm2": self.cell.centerline.area,
            "cell_free_area_mm2": self.cell_free_area,
            "largest_disk_mm": self.largest_disk_diameter,
            "cavity_area_mm2": self.cavity_area,
            "hinge": self.hinge.to_dict(),
            # None for a disk that does not fit a cell
            "single_disk_packing_fractions": {
                f"{d:g}": self.packing_fraction(d) if self.fits(d) else None
                for d in diameters_mm
            },
        }


@functools.cache
def default_hinge() -> Hinge:
    """The hinge of the default :class:`Ring` (the design's)."""
    return Ring().hinge

