r"""Shear modulus against pressure for one cell at a fixed contact network.

VanderWerf et al. (Phys. Rev. Lett. 124, 038004, 2020) showed that, in periodic
packings, the shear modulus of one contact network falls linearly with the
pressure until the network changes; Zhang et al. (Phys. Rev. E 108, 034901,
2023) found that in cells with walls the slope can take either sign. This is
that experiment on one cell of the ring with rigid walls: the walls are
compressed affinely by a factor ``1 - eps`` about the cell's centroid, the disks
relaxed, the virial pressure read (:func:`multiscale.dem.stress.virial_stress`);
then a small affine simple shear ``+-gamma`` (walls and disks) gives
:math:`G = d\Sigma/d\gamma` with :math:`\Sigma = -\Sigma_{xy}` by central
differences. Units are reduced: contact stiffness 1 (``eps = sigma^2``), so
``P`` and ``G`` are in units of the contact stiffness over the cell's height.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from multiscale.dem.contacts import Potential, Walls, contacts
from multiscale.dem.packing import Packing
from multiscale.dem.relax import relax_disks
from multiscale.dem.stress import virial_stress
from multiscale.errors import ConvergenceError
from multiscale.geometry.polygon import Cell

__all__ = ["FixedNetworkShear", "fixed_network_shear"]


@dataclass(frozen=True, eq=False)
class FixedNetworkShear:
    """G against P of one cell; ``same_network`` is True if no contact changed.

    ``slope`` and ``intercept`` are the least-squares line ``G = intercept + slope P``,
    ``max_residual`` its largest deviation relative to the mean G.
    """

    compressions: np.ndarray
    pressures: np.ndarray
    shear_moduli: np.ndarray
    same_network: bool
    slope: float
    intercept: float
    max_residual: float


def _affine(points, centre, scale, gamma):
    p = (points - centre) * scale
    p[:, 0] += gamma * p[:, 1]
    return p + centre


def _state(cell, packing, scale, gamma, guess, radius, tol):
    verts = _affine(cell.centerline.vertices, cell.centerline.centroid, scale, gamma)
    walls = Walls(verts, cell.wall_segments, cell.wall_thickness)
    pot = Potential(eps_pp=(2 * radius) ** 2, eps_pb=radius**2)
    res = relax_disks(guess, packing.radii_mm, walls, pot, force_tolerance=tol)
    if not res.converged:
        raise ConvergenceError(f"single-cell relaxation did not converge ({res.reason})")
    c = contacts(res.positions, packing.radii_mm, walls, pot)
    free_area = Cell.from_vertices(verts, cell.wall_thickness).free_area
    return res.positions, virial_stress(c, free_area), c.network()


def fixed_network_shear(cell: Cell, packing: Packing, compressions, gamma: float = 1e-7,
                        force_tolerance: float = 1e-13) -> FixedNetworkShear:
    """G(P) of ``packing`` in ``cell`` at the given wall compressions ``eps``."""
    radius = float(np.mean(packing.radii_mm))
    centre = cell.centerline.centroid
    pressures, moduli, networks = [], [], []
    guess = packing.positions_mm
    for eps in np.asarray(compressions, dtype=float):
        scale = 1.0 - eps
        guess = _affine(packing.positions_mm, centre, scale, 0.0)
        x, stress, net = _state(cell, packing, scale, 0.0, guess, radius, force_tolerance)
        plus = _state(cell, packing, scale, gamma, _affine(x, centre, 1.0, gamma), radius,
                      force_tolerance)
        minus = _state(cell, packing, scale, -gamma, _affine(x, centre, 1.0, -gamma), radius,
                       force_tolerance)
        pressures.append(stress.pressure)
        moduli.append((plus[1].shear_simple - minus[1].shear_simple) / (2 * gamma))
        networks += [net, plus[2], minus[2]]
    p, g = np.array(pressures), np.array(moduli)
    slope, intercept = np.polyfit(p, g, 1)
    resid = np.max(np.abs(g - (intercept + slope * p))) / abs(np.mean(g))
    return FixedNetworkShear(np.asarray(compressions, dtype=float), p, g,
                             all(n == networks[0] for n in networks), float(slope),
                             float(intercept), float(resid))
