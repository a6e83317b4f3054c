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

Pashine et al., Extreme Mech. Lett. 63, 102055 (2023), eqs. 3-4.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from multiscale._validate import positive_length
from multiscale.dem.contacts import Contacts

__all__ = ["Stress", "virial_stress"]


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
