r"""Weak forms of 2D elasticity, written as on paper (DESIGN.md section 5).

Small strains: :math:`\sigma = \lambda\,\mathrm{tr}\,\varepsilon\,I + 2\mu\varepsilon`,
:math:`a(u, v) = \int \sigma(u) : \varepsilon(v)`.

Large rotations (hinges): the compressible neo-Hookean law

.. math:: W(F) = \frac{\mu}{2}(\mathrm{tr}\,F^TF - 2) - \mu\ln J + \frac{\lambda}{2}(\ln J)^2,
   \qquad P = \mu (F - F^{-T}) + \lambda \ln J\, F^{-T},

with the in-plane deformation gradient F (2x2) and the 2D Lame constant of
:class:`~multiscale.fem.materials.Material` (plane strain: lambda; plane stress:
the reduced lambda-bar). Its linearisation at F = I is the small-strain law of
the same 2D idealisation, so both laws agree for small loads; in plane stress
the thickness change at large strain is neglected (strains in the hinges stay
below a few per cent).

Forms are built by factories that bind the constants; they integrate over
unit thickness (multiply by the part's height h for forces in N).
"""

from __future__ import annotations

import numpy as np
from skfem import BilinearForm, LinearForm
from skfem.helpers import ddot, det, eye, grad, inv, sym_grad, trace, transpose

__all__ = [
    "linear_elasticity",
    "neo_hookean",
    "stress_small_strain",
    "von_mises_plane",
]


def linear_elasticity(material) -> BilinearForm:
    r""":math:`a(u, v) = \int (\lambda\,\mathrm{tr}\,\varepsilon(u) I + 2\mu\varepsilon(u)) :
    \varepsilon(v)` for ``material``."""
    lam, mu = material.lame_lambda_mpa, material.shear_modulus_mpa

    @BilinearForm
    def stiffness(u, v, w):
        eps = sym_grad(u)
        return ddot(eye(lam * trace(eps), 2) + 2.0 * mu * eps, sym_grad(v))

    return stiffness


def neo_hookean(material) -> tuple[LinearForm, BilinearForm]:
    r"""Residual :math:`\int P(F):\nabla v` and tangent :math:`\int \mathrm{d}P[\nabla u]:\nabla v`.

    Both read the current displacement as ``w["disp"]`` (pass
    ``disp=basis.interpolate(u)`` to :func:`skfem.asm`). The tangent:
    :math:`\mathrm{d}P = \mu\,\mathrm{d}F + (\mu - \lambda\ln J) F^{-T}\mathrm{d}F^T F^{-T}
    + \lambda (F^{-T}:\mathrm{d}F) F^{-T}`.
    """
    lam, mu = material.lame_lambda_mpa, material.shear_modulus_mpa

    def kinematics(w):
        gradient = grad(w["disp"])
        deformation = gradient + eye(np.ones_like(gradient[0, 0]), 2)
        inv_t = transpose(inv(deformation))
        return deformation, inv_t, np.log(det(deformation))

    @LinearForm
    def residual(v, w):
        deformation, inv_t, log_j = kinematics(w)
        first_pk = mu * (deformation - inv_t) + lam * log_j * inv_t
        return ddot(first_pk, grad(v))

    @BilinearForm
    def tangent(u, v, w):
        _, inv_t, log_j = kinematics(w)
        du = grad(u)
        term = np.einsum("ij...,kj...,kl...->il...", inv_t, du, inv_t)
        d_pk = mu * du + (mu - lam * log_j) * term + lam * ddot(inv_t, du) * inv_t
        return ddot(d_pk, grad(v))

    return residual, tangent


def stress_small_strain(material, strain: np.ndarray) -> np.ndarray:
    """In-plane stress (2, 2, ...) of the small-strain law for ``strain`` (2, 2, ...), MPa."""
    lam, mu = material.lame_lambda_mpa, material.shear_modulus_mpa
    tr = strain[0, 0] + strain[1, 1]
    out = 2.0 * mu * strain
    out[0, 0] += lam * tr
    out[1, 1] += lam * tr
    return out


def von_mises_plane(stress: np.ndarray, material) -> np.ndarray:
    r"""Von Mises stress of an in-plane stress state (2, 2, ...), MPa.

    Plane stress: :math:`\sigma_{zz} = 0`; plane strain:
    :math:`\sigma_{zz} = \nu(\sigma_{xx} + \sigma_{yy})`.
    """
    sxx, syy, sxy = stress[0, 0], stress[1, 1], stress[0, 1]
    szz = (material.poisson_ratio * (sxx + syy) if material.plane == "strain"
           else np.zeros_like(sxx))
    return np.sqrt(0.5 * ((sxx - syy) ** 2 + (syy - szz) ** 2 + (szz - sxx) ** 2)
                   + 3.0 * sxy**2)
