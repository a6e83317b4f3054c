r"""Bulk and shear moduli from load ramps (DESIGN.md section 4; paper, "Bulk modulus", "Shear").

- Bulk: :math:`B = dP/d\gamma_{area}`, the local slope of the pressure along a
  ramp (:func:`local_slope`, :func:`bulk_modulus`).
- Shear: :math:`\gamma = (a - b)/(\sqrt{2} r_0)` from the ellipse fitted to the
  cavity (:func:`shear_strain`), :math:`\sigma = F/(2 R h)` (:func:`shear_stress`),
  :math:`G = d\sigma/d\gamma` fitted between two forces (:func:`shear_modulus`).
- Reported moduli are normalised by the particles' Young's modulus
  (:func:`normalised`); :func:`g_over_b` is their ratio.

Units: mm, N, MPa (= N/mm²); strains are dimensionless.

Sign of B: the paper writes :math:`B = -dP/d\gamma_{area}` without defining the
sign of its :math:`P` further; here, as in DESIGN.md, ``P > 0`` is a compressive
external pressure and :math:`\gamma_{area} > 0` a shrinking cavity, so that
:math:`B = +dP/d\gamma_{area} > 0` for a stable ring.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import numpy as np

from multiscale._validate import finite_number, integer_at_least
from multiscale.errors import ParameterError
from multiscale.measure._checks import finite_array, positive_scalar, same_length

__all__ = [
    "BulkModulusCurve",
    "ShearModulusFit",
    "bulk_modulus",
    "g_over_b",
    "local_slope",
    "normalised",
    "shear_modulus",
    "shear_strain",
    "shear_stress",
]

logger = logging.getLogger(__name__)

_RANK_TOL = 1e-10


# ------------------------------------------------------------------ local slope
def local_slope(x, y, window: int = 5, degree: int = 2) -> np.ndarray:
    r"""Slope :math:`dy/dx` at every point of a sampled curve, by local least squares.

    At point ``i`` a polynomial of degree ``degree`` in :math:`x - x_i` is fitted
    by least squares to the ``window`` neighbouring points (in the order given,
    i.e. along the ramp); the slope is its linear coefficient, the fit's
    derivative at :math:`x_i`. The window is centred on ``i`` (for odd
    ``window``) and shifted inwards at the ends so that it always holds
    ``window`` points: the end slopes come from one-sided fits.

    Why degree 2 by default: a straight-line fit (``degree=1``) evaluated at
    :math:`x_i` is exact for a line, but for :math:`y = c_0 + c_1 x + c_2 x^2` it
    returns :math:`y'(x_i) + c_2 [2(\bar x - x_i) + \sum d^3/\sum d^2]`
    (:math:`d = x - \bar x` over the window), an :math:`O(h)` error wherever the
    window is not symmetric about :math:`x_i` -- on an uneven grid and at the
    ends. The local quadratic is exact for lines *and* parabolas, so its error is
    :math:`O(h^2)` on any grid, including the ends. On an even grid with a centred
    odd window the two are identical (the quadratic term is orthogonal to the
    linear one), so the default is the paper's "local slope" wherever that is
    well defined, with the curvature bias removed elsewhere.

    Parameters
    ----------
    x, y : (n,) arrays
        The curve's points in ramp order (e.g. area strain and pressure, MPa).
        ``x`` need not be monotonic or evenly spaced, but every window must hold
        at least ``degree + 1`` distinct ``x``.
    window : int
        Points per local fit, ``degree + 1 <= window <= n``.
    degree : {1, 2}
        Degree of the local polynomial.

    Returns
    -------
    (n,) array
        Slope at each point ``x[i]``, in units of ``y`` per unit of ``x``.

    Raises
    ------
    ParameterError
        Non-finite values, arrays of different lengths, a bad ``window`` or
        ``degree``, or a window whose ``x`` values cannot carry the fit.
    """
    x = finite_array("x", x)
    y = finite_array("y", y)
    n = same_length(x=x, y=y)
    degree = integer_at_least("degree", degree, 1)
    if degree > 2:
        raise ParameterError(f"degree must be 1 or 2, got {degree}")
    window = integer_at_least("window", window, degree + 1)
    if window > n:
        raise ParameterError(
            f"window of {window} points needs a curve of at least {window} points, got {n}; "
            f"give a window between {degree + 1} and {n}"
        )
    start = np.clip(np.arange(n) - window // 2, 0, n - window)
    idx = start[:, None] + np.arange(window)
    d = x[idx] - x[:, None]  # (n, window), offsets from the point of evaluation
    scale = np.abs(d).max(axis=1)
    scale = np.where(scale > 0.0, scale, 1.0)
    u = d / scale[:, None]
    vander = u[..., None] ** np.arange(degree + 1)  # (n, window, degree + 1)
    left, sing, right_t = np.linalg.svd(vander, full_matrices=False)
    rank_ok = sing[:, -1] > _RANK_TOL * sing[:, 0]
    if not rank_ok.all():
        i = int(np.argmin(rank_ok))
        raise ParameterError(
            f"the {window} points around point {i} have x = {x[idx[i]].tolist()}: fewer than "
            f"{degree + 1} distinct values, so no slope of degree {degree}; "
            "use a larger window or remove repeated points"
        )
    proj = np.einsum("nwk,nw->nk", left, y[idx]) / sing
    coeffs = np.einsum("nkj,nk->nj", right_t, proj)
    return coeffs[:, 1] / scale


# ---------------------------------------------------------------------- bulk
@dataclass(frozen=True, eq=False)
class BulkModulusCurve:
    """Bulk modulus along a pressure ramp.

    Attributes
    ----------
    pressure : (n,) array
        External pressure of each step (MPa, or normalised by E).
    area_strain : (n,) array
        Area strain of each step, dimensionless.
    modulus : (n,) array
        :math:`B = dP/d\\gamma_{area}` at each step, in the unit of ``pressure``.
    window, degree : int
        Settings of :func:`local_slope`.
    """

    pressure: np.ndarray
    area_strain: np.ndarray
    modulus: np.ndarray
    window: int
    degree: int

    def at(self, pressure) -> float | np.ndarray:
        """B at given pressure(s), linearly interpolated; needs a rising pressure ramp."""
        if np.any(np.diff(self.pressure) <= 0.0):
            raise ParameterError(
                "interpolating B in pressure needs strictly increasing pressures along the "
                f"ramp, got steps {self.pressure.tolist()}"
            )
        p = finite_array("pressure", pressure, ndim=None)
        lo, hi = self.pressure[0], self.pressure[-1]
        if np.any(p < lo) or np.any(p > hi):
            raise ParameterError(f"pressure {p.tolist()} outside the ramp [{lo:g}, {hi:g}]")
        value = np.interp(p, self.pressure, self.modulus)
        return float(value) if value.ndim == 0 else value

    def to_dict(self) -> dict:
        return {"pressure": self.pressure.tolist(), "area_strain": self.area_strain.tolist(),
                "modulus": self.modulus.tolist(), "window": self.window, "degree": self.degree}


def bulk_modulus(pressure, area_strain, window: int = 5, degree: int = 2) -> BulkModulusCurve:
    r"""Bulk modulus :math:`B = dP/d\gamma_{area}` at each step of a pressure ramp.

    Parameters
    ----------
    pressure : (n,) array
        External pressure of each load step, MPa (or normalised by E).
    area_strain : (n,) array
        Area strain :math:`(A^0 - A')/A^0` of each step.
    window, degree : int
        Local fit of :func:`local_slope`.

    Returns
    -------
    BulkModulusCurve
    """
    p = finite_array("pressure", pressure)
    g = finite_array("area_strain", area_strain)
    same_length(pressure=p, area_strain=g)
    b = local_slope(g, p, window=window, degree=degree)
    logger.debug("bulk modulus over %d steps, window %d, degree %d", len(p), window, degree)
    return BulkModulusCurve(p, g, b, int(window), int(degree))


def normalised(value, youngs_modulus_mpa: float) -> float | np.ndarray:
    """A pressure or modulus divided by the particles' Young's modulus E (both MPa)."""
    e = positive_scalar("youngs_modulus_mpa", youngs_modulus_mpa, "MPa")
    v = finite_array("value", value, ndim=None) / e
    return float(v) if v.ndim == 0 else v


def g_over_b(shear_modulus, bulk_modulus) -> float | np.ndarray:
    """Ratio G/B of moduli given at the same pressures (any common unit).

    Raises
    ------
    ParameterError
        If a bulk modulus is not > 0.
    """
    g = finite_array("shear modulus G", shear_modulus, ndim=None)
    b = finite_array("bulk modulus B", bulk_modulus, ndim=None)
    if np.any(b <= 0.0):
        raise ParameterError(f"bulk modulus B must be > 0 for G/B, got {b.tolist()}")
    ratio = g / b
    return float(ratio) if ratio.ndim == 0 else ratio


# --------------------------------------------------------------------- shear
def shear_strain(a, b, r0: float) -> float | np.ndarray:
    r"""The paper's shear strain :math:`\gamma = (a - b)/(\sqrt{2}\, r_0)`.

    ``a`` and ``b`` are the **semi**-major and semi-minor axes of the ellipse
    fitted to the cavity (:class:`multiscale.measure.EllipseFit`), ``r0`` the
    radius of the initial circular cavity. Semi-axes, because the formula
    compares them with a radius: the undeformed cavity has ``a = b = r0``, and
    :math:`(a - b)/r_0` is then the difference of the principal stretches, which
    makes :math:`\gamma` the norm of the deviatoric strain (below). Full axes
    would double :math:`\gamma` and lose that meaning.

    Relation to a continuum shear. An affine map :math:`x \mapsto F x` takes the
    circle of radius :math:`r_0` to an ellipse with semi-axes
    :math:`r_0 \lambda_1 \ge r_0 \lambda_2`, the singular values (principal
    stretches) of :math:`F`.

    - Simple shear :math:`F = [[1, \gamma_s], [0, 1]]`: :math:`F F^T` has trace
      :math:`2 + \gamma_s^2` and determinant 1, so :math:`\lambda_1 \lambda_2 = 1`,
      :math:`\lambda_1^2 + \lambda_2^2 = 2 + \gamma_s^2`, hence
      :math:`(\lambda_1 - \lambda_2)^2 = \gamma_s^2`:
      :math:`\lambda_{1,2} = \sqrt{1 + \gamma_s^2/4} \pm \gamma_s/2` and
      :math:`a - b = r_0 \gamma_s` *exactly*, for any :math:`\gamma_s`. So
      :math:`\gamma = \gamma_s/\sqrt{2}`.
    - Pure shear :math:`F = \mathrm{diag}(1 + \varepsilon, 1 - \varepsilon)`:
      :math:`a - b = 2 r_0 \varepsilon`, :math:`\gamma = \sqrt{2}\,\varepsilon`.
    - Any small deformation :math:`F = I + H` with small strain
      :math:`\varepsilon = (H + H^T)/2`: :math:`\lambda_1 - \lambda_2 =
      2\sqrt{((\varepsilon_{xx} - \varepsilon_{yy})/2)^2 + \varepsilon_{xy}^2}
      + O(|H|^2)`, so :math:`\gamma = \lVert \mathrm{dev}\,\varepsilon \rVert_F`,
      the Frobenius norm of the deviatoric strain (rotation-invariant; the two
      cases above are this norm, exactly).

    Consequently :math:`G = d\sigma/d\gamma` of a material sheared affinely with
    shear stress :math:`\tau = G_c \gamma_s` is :math:`\sqrt{2}\, G_c`. The
    ellipse carries no sign: :math:`\gamma \ge 0` whichever way the ring is
    sheared.

    Parameters
    ----------
    a, b : float or array
        Semi-major and semi-minor axes, mm, ``a >= b > 0``.
    r0 : float
        Radius of the initial cavity, mm (> 0).

    Returns
    -------
    float or array
        Dimensionless shear strain.
    """
    r0 = positive_scalar("initial cavity radius r0", r0, "mm")
    a_arr = finite_array("semi-major axis a", a, ndim=None)
    b_arr = finite_array("semi-minor axis b", b, ndim=None)
    if np.any(b_arr <= 0.0) or np.any(a_arr < b_arr):
        raise ParameterError(
            f"semi-axes must satisfy a >= b > 0 (mm), got a = {a_arr.tolist()}, "
            f"b = {b_arr.tolist()}"
        )
    gamma = (a_arr - b_arr) / (math.sqrt(2.0) * r0)
    return float(gamma) if gamma.ndim == 0 else gamma


def shear_stress(force_n, outer_radius_mm: float, height_mm: float) -> float | np.ndarray:
    r"""Shear stress :math:`\sigma = F/(2 R h)` on the ring's cross-section, MPa.

    Parameters
    ----------
    force_n : float or array
        Tangential force on the top cell, N.
    outer_radius_mm, height_mm : float
        Outer radius R and height h of the ring, mm.
    """
    r = positive_scalar("outer_radius_mm", outer_radius_mm, "mm")
    h = positive_scalar("height_mm", height_mm, "mm")
    sigma = finite_array("force_n", force_n, ndim=None) / (2.0 * r * h)
    return float(sigma) if sigma.ndim == 0 else sigma


@dataclass(frozen=True, eq=False)
class ShearModulusFit:
    """Linear least-squares fit ``stress = modulus * strain + intercept`` in a force window.

    Attributes
    ----------
    modulus : float
        G, MPa (the unit of ``stress``).
    intercept : float
        Stress at zero strain of the fitted line, MPa.
    r_squared : float
        Coefficient of determination of the fit (NaN if the stress is constant).
    residual_rms : float
        Root-mean-square stress residual of the fit, MPa.
    n_points : int
        Points in the force window.
    force_window : tuple of float
        ``(f_min, f_max)`` asked for, N.
    force_range, strain_range : tuple of float
        ``(min, max)`` of the forces (N) and strains of the fitted points.
    selected : (n,) bool array
        Which input points were fitted.
    """

    modulus: float
    intercept: float
    r_squared: float
    residual_rms: float
    n_points: int
    force_window: tuple[float, float]
    force_range: tuple[float, float]
    strain_range: tuple[float, float]
    selected: np.ndarray

    def to_dict(self) -> dict:
        return {"modulus": self.modulus, "intercept": self.intercept,
                "r_squared": self.r_squared, "residual_rms": self.residual_rms,
                "n_points": self.n_points, "force_window": list(self.force_window),
                "force_range": list(self.force_range), "strain_range": list(self.strain_range)}


def shear_modulus(force_n, strain, stress, f_min: float = 2.0,
                  f_max: float = 10.0) -> ShearModulusFit:
    r"""Shear modulus :math:`G = d\sigma/d\gamma` fitted where the ring is shear-jammed.

    A straight line is fitted by least squares to ``stress`` against ``strain``
    over the points whose force lies in ``[f_min, f_max]`` (the paper: 2 N to
    10 N, above the unjammed start and the substrate's friction).

    Parameters
    ----------
    force_n : (n,) array
        Applied tangential force of each step, N (its magnitude along the load).
    strain : (n,) array
        Shear strain of each step (:func:`shear_strain`).
    stress : (n,) array
        Shear stress of each step, MPa (:func:`shear_stress`).
    f_min, f_max : float
        Force window, N, ``f_min < f_max``.

    Returns
    -------
    ShearModulusFit

    Raises
    ------
    ParameterError
        Fewer than 2 points in the window, or all of them at one strain.
    """
    force = finite_array("force_n", force_n)
    gamma = finite_array("strain", strain)
    sigma = finite_array("stress", stress)
    same_length(force_n=force, strain=gamma, stress=sigma)
    f_min = finite_number("f_min", f_min)
    f_max = finite_number("f_max", f_max)
    if not f_min < f_max:
        raise ParameterError(f"force window needs f_min < f_max, got [{f_min:g}, {f_max:g}] N")
    selected = (force >= f_min) & (force <= f_max)
    n_points = int(selected.sum())
    if n_points < 2:
        span = f"[{force.min():g}, {force.max():g}] N" if force.size else "no points"
        raise ParameterError(
            f"{n_points} point(s) with force in [{f_min:g}, {f_max:g}] N (forces span {span}); "
            "a linear fit needs at least 2: widen the window or add load steps"
        )
    x, y = gamma[selected], sigma[selected]
    dx = x - x.mean()
    sxx = float(dx @ dx)
    if sxx <= (1e-12 * max(1.0, float(np.abs(x).max()))) ** 2 * n_points:
        raise ParameterError(
            f"all {n_points} points in the force window have strain {x.mean():g}; "
            "no slope can be fitted"
        )
    slope = float(dx @ (y - y.mean())) / sxx
    intercept = float(y.mean() - slope * x.mean())
    residual = y - (slope * x + intercept)
    ss_res = float(residual @ residual)
    ss_tot = float((y - y.mean()) @ (y - y.mean()))
    r2 = 1.0 - ss_res / ss_tot if ss_tot > 0.0 else math.nan
    logger.debug("G = %g MPa from %d points in [%g, %g] N", slope, n_points, f_min, f_max)
    selected.flags.writeable = False
    return ShearModulusFit(
        modulus=slope, intercept=intercept, r_squared=r2,
        residual_rms=math.sqrt(ss_res / n_points), n_points=n_points,
        force_window=(f_min, f_max),
        force_range=(float(force[selected].min()), float(force[selected].max())),
        strain_range=(float(x.min()), float(x.max())), selected=selected,
    )
