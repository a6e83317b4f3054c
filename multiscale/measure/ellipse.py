r"""Least-squares ellipse fit to points (the sheared cavity; DESIGN.md section 4).

Two stages:

1. Direct algebraic fit (Fitzgibbon, Pilu & Fisher, IEEE TPAMI 21, 476 (1999)) in
   the numerically stable form of Halir & Flusser (WSCG 1998): the conic
   :math:`A x^2 + B xy + C y^2 + D x + E y + F = 0` minimising the algebraic
   residual under the ellipse constraint :math:`4AC - B^2 = 1`, solved as a 3x3
   eigenproblem on centred, scaled coordinates. Exact for points on an ellipse;
   always returns an ellipse if the points are not degenerate.
2. Geometric refinement (optional, default): the centre, semi-axes and angle
   minimising the sum of squared *orthogonal* distances of the points to the
   ellipse (the maximum-likelihood fit for isotropic Gaussian noise), by
   ``scipy.optimize.least_squares`` from the algebraic solution. The distance of
   a point to an ellipse and its foot point are computed robustly by Eberly's
   bisection ("Distance from a point to an ellipse", Geometric Tools, 2013) in
   :mod:`multiscale.measure._ellipse_distance`; the Jacobian follows from the
   foot point (envelope theorem: :math:`\partial d/\partial p = -n \cdot \partial x/\partial p`).
"""

from __future__ import annotations

import logging
import math
import warnings
from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

from multiscale.errors import ParameterError
from multiscale.measure._checks import finite_array
from multiscale.measure._ellipse_distance import foot_points

__all__ = ["EllipseFit", "fit_ellipse"]

logger = logging.getLogger(__name__)

_MIN_POINTS = 5
_DEGENERATE_TOL = 1e-9
_MAX_REFINE_EVALUATIONS = 200  # converged fits take ~5-20


@dataclass(frozen=True, eq=False)
class EllipseFit:
    """An ellipse fitted to points, lengths in mm.

    Attributes
    ----------
    centre : (2,) array, read-only
        Centre, mm.
    semi_major, semi_minor : float
        Semi-axes ``a >= b > 0``, mm.
    angle : float
        Angle of the major axis from the x axis, rad, in ``[-pi/2, pi/2)``
        (meaningless for a circle, ``a == b``).
    rms_residual : float
        Root-mean-square orthogonal distance of the fitted points to the ellipse, mm.
    n_points : int
        Number of points fitted.
    """

    centre: np.ndarray
    semi_major: float
    semi_minor: float
    angle: float
    rms_residual: float
    n_points: int

    def points(self, n: int = 64) -> np.ndarray:
        """``n`` points on the ellipse at equal parametric angles, shape (n, 2), mm."""
        t = np.linspace(0.0, 2.0 * math.pi, n, endpoint=False)
        return _on_ellipse(self.centre, self.semi_major, self.semi_minor, self.angle, t)

    def distances(self, points) -> np.ndarray:
        """Signed orthogonal distance of points (m, 2) to the ellipse, > 0 outside, mm."""
        pts = finite_array("points", points, ndim=2)
        return _signed_distances(pts, self.centre, self.semi_major, self.semi_minor,
                                 self.angle)[0]

    def to_dict(self) -> dict:
        return {"centre": self.centre.tolist(), "semi_major": self.semi_major,
                "semi_minor": self.semi_minor, "angle": self.angle,
                "rms_residual": self.rms_residual, "n_points": self.n_points}


def _rotation(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s], [s, c]])


def _on_ellipse(centre, a, b, angle, t) -> np.ndarray:
    local = np.stack([a * np.cos(t), b * np.sin(t)], axis=1)
    return np.asarray(centre) + local @ _rotation(angle).T


def _signed_distances(points, centre, a, b, angle):
    """Signed distances (m,) and their Jacobian (m, 5) in (cx, cy, a, b, angle)."""
    rot = _rotation(angle)
    q = (points - centre) @ rot  # ellipse frame
    foot, dist = foot_points(q, a, b)
    inside = (q[:, 0] / a) ** 2 + (q[:, 1] / b) ** 2 < 1.0
    signed = np.where(inside, -dist, dist)
    # outward unit normal at the foot point, in the ellipse frame
    normal = np.stack([foot[:, 0] / a**2, foot[:, 1] / b**2], axis=1)
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    cos_t, sin_t = foot[:, 0] / a, foot[:, 1] / b
    jac = np.empty((len(points), 5))
    world_normal = normal @ rot.T
    jac[:, 0] = -world_normal[:, 0]
    jac[:, 1] = -world_normal[:, 1]
    jac[:, 2] = -normal[:, 0] * cos_t
    jac[:, 3] = -normal[:, 1] * sin_t
    # d(foot)/d(angle) = rot' local = rot J local, J = [[0, -1], [1, 0]], in frame: J foot
    jac[:, 4] = -(normal[:, 0] * -foot[:, 1] + normal[:, 1] * foot[:, 0])
    return signed, jac


def _check_points(points) -> np.ndarray:
    pts = finite_array("ellipse points", points, ndim=2)
    if pts.shape[1] != 2:
        raise ParameterError(f"ellipse points must have shape (n, 2), got {pts.shape}")
    n_unique = len(np.unique(pts, axis=0))
    if n_unique < _MIN_POINTS:
        raise ParameterError(
            f"an ellipse fit needs at least {_MIN_POINTS} distinct points, got {n_unique} "
            f"(of {len(pts)})"
        )
    centred = pts - pts.mean(axis=0)
    sing = np.linalg.svd(centred, compute_uv=False)
    if sing[1] <= _DEGENERATE_TOL * sing[0]:
        raise ParameterError(
            f"the {len(pts)} points are collinear (singular values of the centred points "
            f"{sing[0]:.3g} and {sing[1]:.3g} mm); an ellipse needs points spread in 2-D"
        )
    return pts


def _algebraic_fit(pts: np.ndarray) -> tuple[np.ndarray, float, float, float]:
    """Halir-Flusser direct fit; returns centre, semi-axes (a >= b) and angle."""
    mean = pts.mean(axis=0)
    scale = math.sqrt(float(np.mean(np.sum((pts - mean) ** 2, axis=1))))
    x, y = ((pts - mean) / scale).T
    d1 = np.stack([x * x, x * y, y * y], axis=1)
    d2 = np.stack([x, y, np.ones_like(x)], axis=1)
    s1, s2, s3 = d1.T @ d1, d1.T @ d2, d2.T @ d2
    t = -np.linalg.solve(s3, s2.T)
    m = s1 + s2 @ t
    m = np.array([m[2] / 2.0, -m[1], m[0] / 2.0])  # C1^-1 M
    eigval, eigvec = np.linalg.eig(m)
    eigvec = np.real(eigvec)
    cond = 4.0 * eigvec[0] * eigvec[2] - eigvec[1] ** 2
    candidates = np.flatnonzero(cond > 0.0)
    if candidates.size == 0:
        raise ParameterError(
            f"no ellipse fits the {len(pts)} points (the best conic is a hyperbola or a "
            "parabola); give points around a closed convex curve"
        )
    # round-off can admit more than one: keep the smallest eigenvalue, which is the
    # algebraic residual per unit of the constraint
    best = min(candidates, key=lambda k: abs(np.real(eigval[k])))
    a1 = eigvec[:, best]
    coef_a, coef_b, coef_c = a1
    coef_d, coef_e, coef_f = t @ a1
    quad = np.array([[coef_a, coef_b / 2.0], [coef_b / 2.0, coef_c]])
    centre = np.linalg.solve(2.0 * quad, [-coef_d, -coef_e])
    value_at_centre = coef_f + 0.5 * (coef_d * centre[0] + coef_e * centre[1])
    lam, vec = np.linalg.eigh(quad)  # ascending: smallest curvature = major axis
    axes_sq = -value_at_centre / lam
    if np.any(axes_sq <= 0.0):
        raise ParameterError(
            f"the conic fitted to the {len(pts)} points is not a real ellipse "
            f"(squared semi-axes {axes_sq.tolist()} in scaled units)"
        )
    semi = np.sqrt(axes_sq) * scale
    angle = math.atan2(vec[1, 0], vec[0, 0])
    return mean + scale * centre, float(semi[0]), float(semi[1]), angle


def _canonical(a: float, b: float, angle: float) -> tuple[float, float, float]:
    a, b = abs(a), abs(b)
    if b > a:
        a, b, angle = b, a, angle + math.pi / 2.0
    angle = (angle + math.pi / 2.0) % math.pi - math.pi / 2.0
    if angle >= math.pi / 2.0:  # the modulo can round up to pi/2 itself
        angle -= math.pi
    return a, b, angle


def _refine(pts, centre, a, b, angle):
    """Geometric least squares over (cx, cy, log a, log b, angle) from a start."""
    scale = a

    def unpack(p):
        return p[:2], math.exp(p[2]), math.exp(p[3]), p[4]

    def residuals(p):
        return _signed_distances(pts, *unpack(p))[0] / scale

    def jacobian(p):
        c, a_, b_, th = unpack(p)
        jac = _signed_distances(pts, c, a_, b_, th)[1]
        jac[:, 2] *= a_
        jac[:, 3] *= b_
        return jac / scale

    start = np.array([centre[0], centre[1], math.log(a), math.log(b), angle])
    cost0 = 0.5 * float(np.sum(residuals(start) ** 2))
    sol = least_squares(residuals, start, jac=jacobian, method="lm", xtol=1e-15, ftol=1e-15,
                        gtol=1e-15, max_nfev=_MAX_REFINE_EVALUATIONS)
    if sol.status == 0:
        logger.debug("ellipse refinement stopped after %d evaluations (the points are far "
                     "from any ellipse); returning the best one found", sol.nfev)
    if not np.all(np.isfinite(sol.x)):
        warnings.warn(f"geometric ellipse refinement failed ({sol.message}); keeping the "
                      "algebraic fit", RuntimeWarning, stacklevel=3)
        return centre, a, b, angle
    if sol.cost > cost0:  # exact data: the algebraic fit was already optimal up to round-off
        return centre, a, b, angle
    c, a, b, th = unpack(sol.x)
    return (c, *_canonical(a, b, th))


def fit_ellipse(points, refine: bool = True) -> EllipseFit:
    """Fit an ellipse to points by least squares.

    Parameters
    ----------
    points : (n, 2) array
        Points near the ellipse, mm, ``n >= 5`` distinct (e.g. the ring's inner
        nodes); order does not matter.
    refine : bool
        Refine the direct algebraic fit by geometric least squares (orthogonal
        distances). The algebraic fit alone is exact for exact data and biased
        at second order in the noise.

    Returns
    -------
    EllipseFit

    Raises
    ------
    ParameterError
        Fewer than 5 distinct points, NaN or infinite coordinates, collinear
        points, or points that no ellipse fits.
    """
    pts = _check_points(points)
    centre, a, b, angle = _algebraic_fit(pts)
    a, b, angle = _canonical(a, b, angle)
    if refine:
        centre, a, b, angle = _refine(pts, centre, a, b, angle)
    dist = _signed_distances(pts, centre, a, b, angle)[0]
    centre = np.array(centre, dtype=float)
    centre.flags.writeable = False
    fit = EllipseFit(centre=centre, semi_major=float(a), semi_minor=float(b), angle=float(angle),
                     rms_residual=float(np.sqrt(np.mean(dist**2))), n_points=len(pts))
    logger.debug("ellipse fit to %d points: a = %g, b = %g mm, rms %g mm", len(pts), a, b,
                 fit.rms_residual)
    return fit
