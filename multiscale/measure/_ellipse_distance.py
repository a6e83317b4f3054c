"""Closest point on an ellipse to given points (Eberly's robust bisection).

D. Eberly, "Distance from a point to an ellipse, an ellipsoid, or a
hyperellipsoid", Geometric Tools (2013). In the ellipse's own frame (axes along
x and y, semi-axes ``e0 >= e1``) and by symmetry in the first quadrant, the foot
point of ``y`` is ``x_i = e_i^2 y_i / (t + e_i^2)`` with ``t`` the unique root of
``F(t) = sum_i (e_i y_i / (t + e_i^2))^2 - 1`` on ``t > -e1^2``; in the scaled
variable ``s = t / e1^2`` the root is bracketed and found by bisection, to the
last bit of ``s + 1`` (Eberly bisects to the last bit of ``s``, which near the
ellipse, ``s ~ 0``, runs down through the subnormals for ~1000 steps without
changing the foot point). Points on the axes are handled in closed form.
"""

from __future__ import annotations

import numpy as np

__all__ = ["foot_points"]

_MAX_BISECTIONS = 200  # each halves the bracket; ~60-110 are used
_EPS = np.finfo(float).eps


def _root(r0, z0, z1, g):
    """Root ``s`` of ``(r0 z0/(s + r0))^2 + (z1/(s + 1))^2 - 1`` (arrays, z0, z1 > 0)."""
    n0 = r0 * z0
    s0 = z1 - 1.0
    s1 = np.where(g < 0.0, 0.0, np.hypot(n0, z1) - 1.0)
    s = 0.5 * (s0 + s1)
    active = np.ones(s.shape, dtype=bool)
    for _ in range(_MAX_BISECTIONS):
        s = np.where(active, 0.5 * (s0 + s1), s)
        active &= (s != s0) & (s != s1) & (s1 - s0 > _EPS * np.maximum(1.0, np.abs(s)))
        if not active.any():
            break
        value = (n0 / (s + r0)) ** 2 + (z1 / (s + 1.0)) ** 2 - 1.0
        s0 = np.where(active & (value > 0.0), s, s0)
        s1 = np.where(active & (value < 0.0), s, s1)
        active &= value != 0.0
    return s


def _first_quadrant(y0, y1, e0, e1):
    """Foot points for y0, y1 >= 0 and e0 >= e1 > 0."""
    x0 = np.empty_like(y0)
    x1 = np.empty_like(y1)
    generic = (y0 > 0.0) & (y1 > 0.0)
    if generic.any():
        g0, g1 = y0[generic], y1[generic]
        z0, z1 = g0 / e0, g1 / e1
        g = z0**2 + z1**2 - 1.0
        r0 = (e0 / e1) ** 2
        s = _root(r0, z0, z1, g)
        on = g == 0.0
        x0[generic] = np.where(on, g0, r0 * g0 / (s + r0))
        x1[generic] = np.where(on, g1, g1 / (s + 1.0))
    on_minor = (y0 <= 0.0) & (y1 > 0.0)  # on the minor axis
    x0[on_minor] = 0.0
    x1[on_minor] = e1
    on_major = y1 <= 0.0  # on the major axis (including the centre)
    if on_major.any():
        numer = e0 * y0[on_major]
        denom = e0**2 - e1**2
        inner = numer < denom
        ratio = np.where(inner, numer / np.where(denom > 0.0, denom, 1.0), 1.0)
        x0[on_major] = np.where(inner, e0 * ratio, e0)
        x1[on_major] = np.where(inner, e1 * np.sqrt(np.clip(1.0 - ratio**2, 0.0, None)), 0.0)
    return x0, x1


def foot_points(q: np.ndarray, a: float, b: float) -> tuple[np.ndarray, np.ndarray]:
    """Closest points on the ellipse ``(x/a)^2 + (y/b)^2 = 1`` and the distances.

    Parameters
    ----------
    q : (m, 2) array
        Points in the ellipse's frame (centre at the origin, axes along x, y).
    a, b : float
        Semi-axes along x and y (> 0, either may be the larger).

    Returns
    -------
    foot : (m, 2) array
        Closest point on the ellipse to each point.
    distance : (m,) array
        Unsigned distance.
    """
    swap = b > a
    e0, e1 = (b, a) if swap else (a, b)
    cols = (1, 0) if swap else (0, 1)
    y0, y1 = np.abs(q[:, cols[0]]), np.abs(q[:, cols[1]])
    x0, x1 = _first_quadrant(y0, y1, e0, e1)
    foot = np.empty_like(q)
    foot[:, cols[0]] = np.copysign(x0, q[:, cols[0]])
    foot[:, cols[1]] = np.copysign(x1, q[:, cols[1]])
    return foot, np.hypot(*(q - foot).T)
