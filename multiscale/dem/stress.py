r"""Virial stress of a disk packing (paper eqs. 3-4).

.. math::

    \Sigma_{\alpha\beta} = \frac{1}{A}\Big(\sum_{j<k} f^{pp}_{jk\alpha} r^{pp}_{jk\beta}
    + \sum_{i,j} f^{pb}_{ji\alpha} r^{pb}_{ji\beta}\Big)

where :math:`f^{pp}_{jk}` is the force on disk j from disk k and
:math:`r^{pp}_{jk} = x_j - x_k`; :math:`f^{pb}_{ji}` is the force on disk j from
wall i and :math:`r^{pb}_{ji}` runs from the contact point on the wall's face to
the centre of disk j. Each disk pair is counted once. Repulsive contacts give a
positive pressure :math:`P = (\Sigma_{xx} + \Sigma_{yy})/2`; the shear stress is
:math:`-\Sigma_{xy}` in simple shear and :math:`(\Sigma_{xx} - \Sigma_{yy})/2`
in pure shear. Units: force x length / area (eps/sigma^2 in reduced units, N/mm
in the ring model, where dividing by the height gives MPa).

For central forces :math:`f_c \parallel r_c`, so the trace needs no tensor:
:math:`P = \frac{1}{2A}\sum_c |f_c|\,|r_c|` (:func:`virial_pressure`, the
compiled form that the jamming protocol reads after every relaxation).

Pashine et al., Extreme Mech. Lett. 63, 102055 (2023), eqs. 3-4.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from multiscale._validate import positive_length
from multiscale.dem.contacts import Contacts
from multiscale.dem.potentials import disk_wall, repulsive_force

__all__ = ["Stress", "virial_pressure", "virial_stress"]


@dataclass(frozen=True, eq=False)
class Stress:
    """Virial stress tensor and its parts, each (2, 2)."""

    particle_particle: np.ndarray
    particle_wall: np.ndarray

    @property
    def tensor(self) -> np.ndarray:
        """Total stress, (2, 2)."""
        return self.particle_particle + self.particle_wall

    @property
    def pressure(self) -> float:
        """P = (Sigma_xx + Sigma_yy) / 2."""
        return 0.5 * float(np.trace(self.tensor))

    @property
    def shear_simple(self) -> float:
        """Shear stress in simple shear, -Sigma_xy."""
        return -float(self.tensor[0, 1])

    @property
    def shear_pure(self) -> float:
        """Shear stress in pure shear, (Sigma_xx - Sigma_yy) / 2."""
        return 0.5 * float(self.tensor[0, 0] - self.tensor[1, 1])


def virial_stress(contacts: Contacts, area: float) -> Stress:
    """The virial stress of the contacts over the area ``area`` (the cell's free area).

    Parameters
    ----------
    contacts : Contacts
        From :func:`multiscale.dem.contacts.contacts`.
    area : float
        Area of the confining region.
    """
    area = positive_length("area", area)
    f_pp = contacts.pp_forces[:, None] * contacts.pp_normals  # on j from k
    r_pp = contacts.pp_distances[:, None] * contacts.pp_normals  # x_j - x_k
    f_pw = contacts.pw_forces[:, None] * contacts.pw_normals  # on the disk from the wall
    r_pw = contacts.pw_gaps[:, None] * contacts.pw_normals  # contact point -> centre
    pp = np.einsum("ca,cb->ab", f_pp, r_pp) / area
    pw = np.einsum("ca,cb->ab", f_pw, r_pw) / area
    return Stress(pp, pw)


@njit(cache=True)
def virial_pressure(pos, system, area):
    """P = (Sigma_xx + Sigma_yy) / 2 of the disks of ``system`` (a DiskSystem) at ``pos``.

    ``(1 / 2A) sum_c |f_c| |r_c|`` over the disk pairs then the disk-wall pairs
    (``r`` the centre distance, or the gap from the wall's face); units of the
    system's ``eps / length^2``. No allocation: the jamming protocol calls it
    after every relaxation.
    """
    s = system
    total = 0.0
    for c in range(s.pp.shape[0]):
        j, k = s.pp[c, 0], s.pp[c, 1]
        dx = pos[j, 0] - pos[k, 0]
        dy = pos[j, 1] - pos[k, 1]
        sigma = s.radii[j] + s.radii[k]
        r = np.sqrt(dx * dx + dy * dy)
        if r < sigma:
            total += repulsive_force(1.0 - r / sigma, s.eps_pp, sigma, s.alpha) * r
    for c in range(s.pw.shape[0]):
        j = s.pw[c, 0]
        gap = disk_wall(pos, j, s.nodes, s.segments, s.pw[c, 1], s.half_thickness)[6]
        if gap < s.radii[j]:
            total += repulsive_force(1.0 - gap / s.radii[j], s.eps_pb, s.radii[j], s.alpha) * gap
    return 0.5 * total / area
