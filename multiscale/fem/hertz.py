"""Closed forms the FEM is checked against (DESIGN.md section 5).

Units: mm, N, MPa. ``force_per_length`` is P' = F / h (N/mm).
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "hertz_half_width",
    "hertz_peak_pressure",
    "hertz_pressure",
    "disk_diametral_approach",
    "lame_cylinder_displacement",
    "lame_cylinder_stress",
    "combined_modulus",
    "combined_radius",
]


def combined_modulus(e1_star: float, e2_star: float = math.inf) -> float:
    r"""Contact modulus :math:`1/E^* = 1/E_1^* + 1/E_2^*` (rigid body: ``inf``)."""
    return 1.0 / (1.0 / e1_star + 1.0 / e2_star)


def combined_radius(r1: float, r2: float = math.inf) -> float:
    r"""Relative radius :math:`1/R^* = 1/R_1 + 1/R_2` (flat: ``inf``)."""
    return 1.0 / (1.0 / r1 + 1.0 / r2)


def hertz_half_width(force_per_length, radius_mm, modulus_mpa):
    r"""Half-width of a Hertz line contact, :math:`a^2 = 4 P' R^* / (\pi E^*)`.

    Johnson, *Contact Mechanics* (1985), eq. (4.43). ``radius_mm`` is R*,
    ``modulus_mpa`` is E* (E in plane stress, E/(1-nu^2) in plane strain).
    """
    return np.sqrt(4.0 * np.asarray(force_per_length) * radius_mm / (math.pi * modulus_mpa))


def hertz_peak_pressure(force_per_length, radius_mm, modulus_mpa):
    r"""Peak pressure of a Hertz line contact, :math:`p_0 = 2 P' / (\pi a)`."""
    a = hertz_half_width(force_per_length, radius_mm, modulus_mpa)
    return 2.0 * np.asarray(force_per_length) / (math.pi * a)


def hertz_pressure(x_mm, force_per_length, radius_mm, modulus_mpa):
    r"""Pressure :math:`p(x) = p_0 \sqrt{1 - x^2/a^2}` inside the contact, 0 outside."""
    a = hertz_half_width(force_per_length, radius_mm, modulus_mpa)
    p0 = hertz_peak_pressure(force_per_length, radius_mm, modulus_mpa)
    ratio = np.clip(1.0 - (np.asarray(x_mm) / a) ** 2, 0.0, None)
    return p0 * np.sqrt(ratio)


def disk_diametral_approach(force_per_length, radius_mm, modulus_mpa):
    r"""Decrease of the diameter of a disk compressed between two rigid plates.

    :math:`\delta = (2P'/(\pi E^*)) (2\ln(4R/a) - 1)` (Johnson 1985, section 5.6),
    the estimate behind :meth:`multiscale.calibration.Calibration.default`. The
    FEM (``disk-plates``) agrees with it within 0.5 % from 1 to 50 N on a 20 mm
    disk (``tests/fem/test_hertz.py``).
    """
    p = np.asarray(force_per_length, dtype=float)
    a = hertz_half_width(p, radius_mm, modulus_mpa)
    return 2.0 * p / (math.pi * modulus_mpa) * (2.0 * np.log(4.0 * radius_mm / a) - 1.0)


def lame_cylinder_displacement(r, inner_radius, outer_radius, pressure_mpa, material):
    r"""Radial displacement of a thick cylinder under internal pressure (Lame).

    :math:`\sigma_{rr} = A - B/r^2`, :math:`\sigma_{\theta\theta} = A + B/r^2` with
    :math:`A = p a^2/(b^2-a^2)`, :math:`B = p a^2 b^2/(b^2-a^2)`; the 2D law of
    ``material`` (:class:`multiscale.fem.materials.Material`) gives
    :math:`u_r = r \varepsilon_{\theta\theta}`.
    """
    a, b, p = inner_radius, outer_radius, pressure_mpa
    big_a = p * a**2 / (b**2 - a**2)
    big_b = p * a**2 * b**2 / (b**2 - a**2)
    s_rr = big_a - big_b / r**2
    s_tt = big_a + big_b / r**2
    lam, mu = material.lame_lambda_mpa, material.shear_modulus_mpa
    # invert the 2D law: s = lam tr(e) I + 2 mu e
    trace = (s_rr + s_tt) / (2.0 * (lam + mu))
    e_tt = (s_tt - lam * trace) / (2.0 * mu)
    return r * e_tt


def lame_cylinder_stress(r, inner_radius, outer_radius, pressure_mpa):
    """(sigma_rr, sigma_tt) of the thick cylinder of :func:`lame_cylinder_displacement`."""
    a, b, p = inner_radius, outer_radius, pressure_mpa
    big_a = p * a**2 / (b**2 - a**2)
    big_b = p * a**2 * b**2 / (b**2 - a**2)
    return big_a - big_b / r**2, big_a + big_b / r**2
