"""The packing fractions the paper reports, and what they fix of the cell.

Single disks of 44, 44.5 and 45 mm fill the cell to phi = 0.730, 0.746 and 0.763
(Pashine et al. 2023, Fig. 5): one free area A, from ``phi_i = pi d_i^2 / (4 A)``
in least squares, ``1/A = sum a_i phi_i / sum a_i^2`` with ``a_i = pi d_i^2 / 4``
(2084.1 mm2; each phi is given to 3 digits, so A is known to about +-1 mm2). The
45 mm disk "starts in a jammed state": it just fits, so the largest disk is 45 mm
(plus 1 um, so that a preset written to 0.1 um still holds it). The densest jammed
6- and 7-disk packings of the paper's cell have phi = 0.699 and 0.747.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

from multiscale._validate import finite_number, integer_at_least, positive_length
from multiscale.errors import ParameterError

__all__ = ["PaperTargets"]


@dataclass(frozen=True)
class PaperTargets:
    """Target measures of one cell (lengths in mm).

    Attributes
    ----------
    single_disk_mm, single_disk_phi : tuple of float
        Single-disk diameters and their packing fractions (fix the free area).
    largest_disk_mm : float
        Diameter of the largest disk that fits the cell.
    particles, densest_phi : tuple
        Disk counts and the packing fraction of their densest jammed packing.
    """

    single_disk_mm: tuple[float, ...] = (44.0, 44.5, 45.0)
    single_disk_phi: tuple[float, ...] = (0.730, 0.746, 0.763)
    largest_disk_mm: float = 45.001
    particles: tuple[int, ...] = (6, 7)
    densest_phi: tuple[float, ...] = (0.699, 0.747)

    def __post_init__(self):
        set_ = object.__setattr__
        set_(self, "single_disk_mm", tuple(positive_length("single-disk diameter", d)
                                           for d in self.single_disk_mm))
        set_(self, "single_disk_phi", tuple(finite_number("single-disk phi", p)
                                            for p in self.single_disk_phi))
        set_(self, "particles", tuple(integer_at_least("particles", n, 1)
                                      for n in self.particles))
        set_(self, "densest_phi", tuple(finite_number("densest phi", p)
                                        for p in self.densest_phi))
        set_(self, "largest_disk_mm", positive_length("largest_disk_mm", self.largest_disk_mm))
        if not self.single_disk_mm or len(self.single_disk_mm) != len(self.single_disk_phi):
            raise ParameterError(f"{len(self.single_disk_mm)} single-disk diameters for "
                                 f"{len(self.single_disk_phi)} packing fractions; give one phi "
                                 "per diameter (at least one)")
        if len(self.particles) != len(self.densest_phi):
            raise ParameterError(f"{len(self.particles)} disk counts for "
                                 f"{len(self.densest_phi)} densest packing fractions; give one "
                                 "phi per count")
        for phi in (*self.single_disk_phi, *self.densest_phi):
            if not 0.0 < phi < math.pi / (2.0 * math.sqrt(3.0)):
                raise ParameterError(f"a packing fraction must lie in (0, 0.9069) (the densest "
                                     f"disk packing), got {phi!r}")

    @property
    def free_area_mm2(self) -> float:
        """The free area that fits the single-disk phi best (least squares), mm2."""
        areas = [math.pi * d**2 / 4.0 for d in self.single_disk_mm]
        inverse = sum(a * p for a, p in zip(areas, self.single_disk_phi, strict=True)) / sum(
            a * a for a in areas)
        return 1.0 / inverse

    def to_dict(self) -> dict:
        return {**asdict(self), "free_area_mm2": self.free_area_mm2}
