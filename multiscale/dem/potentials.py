r"""Purely repulsive contact potentials: the pointwise formulas (DESIGN.md section 3).

Disk-disk (paper eq. 1) and disk-wall (paper eq. 2), with a general exponent
:math:`\alpha` (2: linear spring, 5/2: Hertz):

.. math::

    U_{pp} = \frac{\epsilon_{pp}}{\alpha}\Big(1 - \frac{r}{\sigma}\Big)^\alpha
    \Theta\Big(1 - \frac{r}{\sigma}\Big), \qquad
    U_{pb} = \frac{\epsilon_{pb}}{\alpha}\Big(1 - \frac{d}{R}\Big)^\alpha
    \Theta\Big(1 - \frac{d}{R}\Big),

with :math:`\sigma = R_j + R_k` and :math:`d` the distance from the disk's centre
to the wall's face (distance to the centre-line segment minus half the wall
thickness). For :math:`\alpha = 2` these are the paper's
:math:`\frac{\epsilon}{2}(1 - r/\sigma)^2`.

Pashine et al., Extreme Mech. Lett. 63, 102055 (2023), eqs. 1-2.

The functions here act on one contact (scalars) and are compiled with numba so
that the loops of :mod:`multiscale.dem.contacts` can inline them.
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = [
    "closest_point_on_segment",
    "add_wall_force",
    "disk_wall",
    "point_wall",
    "repulsive_contact",
    "repulsive_energy",
    "repulsive_force",
    "repulsive_stiffness",
]


@njit(cache=True)
def repulsive_energy(overlap: float, eps: float, alpha: float) -> float:
    r"""Energy of one contact.

    :math:`U = \frac{\epsilon}{\alpha}\,\xi^\alpha` for the overlap
    :math:`\xi = 1 - r/\sigma > 0`, else 0.
    """
    if overlap <= 0.0:
        return 0.0
    return eps / alpha * overlap**alpha


@njit(cache=True)
def repulsive_force(overlap: float, eps: float, length: float, alpha: float) -> float:
    r"""Magnitude of the repulsion of one contact.

    :math:`-\partial U/\partial r = \frac{\epsilon}{\sigma}\,\xi^{\alpha-1}`;
    ``length`` is the potential's range :math:`\sigma` (disk-disk) or :math:`R` (disk-wall).
    """
    if overlap <= 0.0:
        return 0.0
    return eps / length * overlap ** (alpha - 1.0)


@njit(cache=True, inline="always")
def repulsive_contact(overlap: float, eps: float, length: float, alpha: float):
    r"""``(energy, force)`` of one contact that overlaps (``overlap > 0``).

    :func:`repulsive_energy` and :func:`repulsive_force` at once, with the linear
    spring (``alpha = 2``) written without a power: :math:`\tfrac{\epsilon}{2}\xi^2`
    and :math:`\tfrac{\epsilon}{\sigma}\xi` (the ring's hot path; equal to the
    general formulas to round-off).
    """
    if alpha == 2.0:
        return 0.5 * eps * overlap * overlap, eps / length * overlap
    return repulsive_energy(overlap, eps, alpha), repulsive_force(overlap, eps, length, alpha)


@njit(cache=True)
def repulsive_stiffness(overlap: float, eps: float, length: float, alpha: float) -> float:
    r""":math:`\partial^2 U/\partial r^2 = \frac{\epsilon(\alpha-1)}{\sigma^2}\,\xi^{\alpha-2}`."""
    if overlap <= 0.0:
        return 0.0
    return eps * (alpha - 1.0) / (length * length) * overlap ** (alpha - 2.0)


@njit(cache=True)
def closest_point_on_segment(px, py, ax, ay, bx, by):
    """Closest point of segment a-b to point p.

    Returns ``(s, cx, cy)`` with ``c = a + s (b - a)`` and ``0 <= s <= 1``.
    """
    ex, ey = bx - ax, by - ay
    length2 = ex * ex + ey * ey
    s = ((px - ax) * ex + (py - ay) * ey) / length2 if length2 > 0.0 else 0.0
    if s < 0.0:
        s = 0.0
    elif s > 1.0:
        s = 1.0
    return s, ax + s * ex, ay + s * ey


@njit(cache=True)
def point_wall(px, py, ax, ay, bx, by, half_thickness):
    """Geometry of point p against the wall whose centre-line is the segment a-b.

    Returns ``(s, dx, dy, dist, gap)``: the closest point's parameter ``s``
    (``c = a + s (b - a)``), the vector from it to ``p``, its length, and the gap
    to the wall's face (``dist - half_thickness``).
    """
    s, cx, cy = closest_point_on_segment(px, py, ax, ay, bx, by)
    dx = px - cx
    dy = py - cy
    dist = np.sqrt(dx * dx + dy * dy)
    return s, dx, dy, dist, dist - half_thickness


@njit(cache=True)
def disk_wall(pos, j, nodes, segments, w, half_thickness):
    """Geometry of disk j against wall segment w (:func:`point_wall` by indices).

    Returns ``(a, b, s, dx, dy, dist, gap)``: the segment's nodes, then
    :func:`point_wall` of the disk's centre.
    """
    a, b = segments[w, 0], segments[w, 1]
    s, dx, dy, dist, gap = point_wall(pos[j, 0], pos[j, 1], nodes[a, 0], nodes[a, 1],
                                      nodes[b, 0], nodes[b, 1], half_thickness)
    return a, b, s, dx, dy, dist, gap


@njit(cache=True, inline="always")
def add_wall_force(f_disk, j, f_node, a, b, s, fx, fy):
    """Add the force ``(fx, fy)`` of wall segment a-b on disk j, and its reaction on the nodes.

    The disk presses on the closest point ``c = a + s (b - a)``: node ``a`` takes
    ``(1 - s)`` and node ``b`` takes ``s`` of the reaction, exactly minus the
    gradient of the contact's energy with respect to the nodes. ``f_disk`` and
    ``f_node`` may be one array (the ring's).
    """
    f_disk[j, 0] += fx
    f_disk[j, 1] += fy
    f_node[a, 0] -= (1.0 - s) * fx
    f_node[a, 1] -= (1.0 - s) * fy
    f_node[b, 0] -= s * fx
    f_node[b, 1] -= s * fy
