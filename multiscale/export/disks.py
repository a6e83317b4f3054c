"""The disks to print: where they sit in the cells and how big they are printed.

A :class:`DiskFill` holds disk centres and diameters in the frame of cell 0
(as in ``packings.json``); cell k holds the same disks turned by
``2 pi k / n_cells`` about the ring's centre. Each disk is printed
``clearance`` smaller in diameter than the packing's, so that a jammed packing
(disks touching each other and the walls' faces) goes in by hand with a gap of
``clearance`` between touching disks and ``clearance/2`` at a wall.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from multiscale._validate import nonnegative_length, positive_length
from multiscale.dem.packing import Packing
from multiscale.errors import ConfigError, GeometryError, ParameterError
from multiscale.geometry import DISK_CLEARANCE_MM, Ring

__all__ = ["DEFAULT_CLEARANCE_MM", "DiskFill"]

#: Diameter clearance of a printed disk, mm (:data:`multiscale.geometry.DISK_CLEARANCE_MM`).
DEFAULT_CLEARANCE_MM = DISK_CLEARANCE_MM
#: A packing's disk may cross its cell's free region by this much (jammed contacts), mm.
_CONTACT_TOL_MM = 1e-3


@dataclass(frozen=True, eq=False)
class DiskFill:
    """Disks in cell 0 of a ring: centres (N, 2) mm, diameters (N,) mm, clearance mm.

    Build it with :meth:`from_packing` or :meth:`single`, which validate it
    against the ring.
    """

    positions_mm: np.ndarray
    diameters_mm: np.ndarray
    clearance_mm: float = DEFAULT_CLEARANCE_MM

    @property
    def n_disks(self) -> int:
        return len(self.diameters_mm)

    @property
    def printed_diameters_mm(self) -> np.ndarray:
        """Diameters as printed: the packing's minus the clearance, mm."""
        return self.diameters_mm - self.clearance_mm

    # ---------------------------------------------------------- construction
    @classmethod
    def single(cls, ring: Ring, diameter_mm: float,
               clearance_mm: float = DEFAULT_CLEARANCE_MM) -> DiskFill:
        """One disk per cell at the cell's inscribed centre.

        Raises
        ------
        ParameterError
            if the clearance is negative or not smaller than the diameter.
        GeometryError
            if the printed disk (diameter minus clearance) is larger than the
            largest disk that fits the cell.
        """
        diameter = positive_length("disk diameter", diameter_mm)
        clearance = _clearance(clearance_mm, diameter)
        largest = ring.largest_disk_diameter
        if diameter - clearance > largest * (1.0 + 1e-9):
            raise GeometryError(
                f"a disk of {diameter:g} mm minus the {clearance:g} mm clearance "
                f"({diameter - clearance:g} mm) does not fit a cell: the largest disk is "
                f"{largest:.4g} mm (use --disk-diameter <= {largest + clearance:.4g})")
        centre = ring.cell.free_region.inscribed_circle()[0]
        return cls(np.array([centre], dtype=float), np.array([diameter]), clearance)

    @classmethod
    def from_packing(cls, ring: Ring, packing: Packing,
                     clearance_mm: float = DEFAULT_CLEARANCE_MM) -> DiskFill:
        """The disks of a jammed packing of cell 0 of ``ring``.

        Raises
        ------
        ConfigError
            if the packing was made for another cell or has no disks.
        ParameterError
            if the clearance is negative or not smaller than the smallest disk.
        GeometryError
            if a disk leaves the cell's free region, or printed disks overlap.
        """
        if packing.n_disks == 0:
            raise ConfigError("the packing has no disks")
        _same_cell(ring, packing)
        diameters = 2.0 * packing.radii_mm
        if np.any(diameters <= 0.0) or not np.all(np.isfinite(packing.positions_mm)):
            raise ConfigError("the packing has a disk of radius <= 0 or a position that is "
                              "not finite")
        clearance = _clearance(clearance_mm, float(diameters.min()))
        free = ring.cell.free_region
        outside = packing.radii_mm - free.signed_distances(packing.positions_mm)
        worst = int(np.argmax(outside))
        if outside[worst] > _CONTACT_TOL_MM:
            raise GeometryError(
                f"disk {worst} of the packing (diameter {diameters[worst]:.4g} mm at "
                f"{np.round(packing.positions_mm[worst], 3).tolist()}) leaves the cell's free "
                f"region by {outside[worst]:.4g} mm; the packing does not fit this ring's cell")
        fill = cls(packing.positions_mm.copy(), diameters, clearance)
        fill._check_no_overlap()
        return fill

    def _check_no_overlap(self) -> None:
        if self.n_disks < 2:
            return
        d = np.linalg.norm(self.positions_mm[:, None] - self.positions_mm[None], axis=-1)
        reach = (self.printed_diameters_mm[:, None] + self.printed_diameters_mm[None]) / 2.0
        gap = d - reach + np.eye(self.n_disks) * 1e9
        j, k = np.unravel_index(np.argmin(gap), gap.shape)
        if gap[j, k] < -_CONTACT_TOL_MM:
            raise GeometryError(
                f"printed disks {j} and {k} of the packing overlap by {-gap[j, k]:.4g} mm even "
                f"after the {self.clearance_mm:g} mm clearance; the packing is not jammed "
                "without overlaps (or use a larger --clearance)")

    # --------------------------------------------------------------- queries
    def part_names(self) -> list[str]:
        """Part name of each disk: ``disk`` when all are printed alike, else ``disk_<d>mm``."""
        rounded = np.round(self.printed_diameters_mm, 3)
        if np.all(rounded == rounded[0]):
            return ["disk"] * self.n_disks
        return [f"disk_{d:.3f}mm".replace(".000mm", "mm") for d in rounded]

    def centres_in_ring(self, ring: Ring) -> np.ndarray:
        """Disk centres in every cell: shape (n_cells, N, 2), mm."""
        angles = 2.0 * np.pi * np.arange(ring.n_cells) / ring.n_cells
        c, s = np.cos(angles), np.sin(angles)
        x, y = self.positions_mm[:, 0], self.positions_mm[:, 1]
        return np.stack([c[:, None] * x - s[:, None] * y, s[:, None] * x + c[:, None] * y],
                        axis=-1)


def _clearance(value, smallest_diameter: float) -> float:
    clearance = nonnegative_length("clearance", value)
    if clearance >= smallest_diameter:
        raise ParameterError(
            f"clearance {clearance:g} mm is not smaller than the disk diameter "
            f"{smallest_diameter:g} mm; use a clearance of a few tenths of a mm (default "
            f"{DEFAULT_CLEARANCE_MM:g})")
    return clearance


def _same_cell(ring: Ring, packing: Packing) -> None:
    mine = ring.cell.centerline.vertices
    theirs = packing.cell_vertices_mm
    same = len(theirs) == len(mine) and any(
        np.allclose(np.roll(seq, k, axis=0), mine, atol=1e-3)
        for seq in (theirs, theirs[::-1]) for k in range(len(mine)))
    if not same or abs(packing.wall_thickness_mm - ring.wall_thickness) > 1e-6:
        raise ConfigError(
            f"the packing was made for another cell (vertices {np.round(theirs, 3).tolist()}, "
            f"wall {packing.wall_thickness_mm:g} mm) than cell 0 of this ring (vertices "
            f"{np.round(mine, 3).tolist()}, wall {ring.wall_thickness:g} mm); use the ring's "
            "config file that the packings were enumerated with")
