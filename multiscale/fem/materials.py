"""Linear-elastic constants of the printed parts and their 2D idealisation.

Units: MPa. The parts are 10 mm tall plates loaded in their plane, so the
default 2D idealisation is plane stress; plane strain is the option for parts
much taller than their in-plane size.

Defaults
--------
- Solid printed PLA: ``E = 3500 MPa``, ``nu = 0.35``
  (:data:`multiscale.calibration.PLA_YOUNGS_MPA`, :data:`~multiscale.calibration.PLA_POISSON`;
  the upper end of the 2.2-3.5 GPa datasheet range of FDM PLA, e.g. Prusament PLA).
- The disks of the paper are printed at 20 % infill. The paper does not give
  their effective modulus, and we know no measurement of it; the default of
  the particle modulus is therefore the solid value, and it is a parameter
  (``--youngs``, ``particle_youngs_modulus_mpa``). Force-approach curves depend
  on ``F / (E h)`` only (linear elasticity, frictionless contact), so a measured
  effective E rescales them exactly.
"""

from __future__ import annotations

from dataclasses import dataclass

from multiscale._validate import finite_number
from multiscale.calibration import PLA_POISSON, PLA_YOUNGS_MPA
from multiscale.errors import ParameterError

__all__ = ["PLANES", "Material"]

#: The 2D idealisations.
PLANES = ("stress", "strain")


@dataclass(frozen=True)
class Material:
    """An isotropic elastic solid in a 2D idealisation.

    Parameters
    ----------
    youngs_modulus_mpa : float
        Young's modulus E, MPa (> 0).
    poisson_ratio : float
        nu, in (-1, 0.5).
    plane : str
        ``"stress"`` (default) or ``"strain"``.

    Raises
    ------
    ParameterError
        for a value out of range, naming the value and the valid range.
    """

    youngs_modulus_mpa: float = PLA_YOUNGS_MPA
    poisson_ratio: float = PLA_POISSON
    plane: str = "stress"

    def __post_init__(self):
        e = finite_number("youngs_modulus_mpa", self.youngs_modulus_mpa)
        if e <= 0.0:
            raise ParameterError(f"Young's modulus must be > 0 MPa, got {e!r}; "
                                 "PLA is about 3500 MPa")
        nu = finite_number("poisson_ratio", self.poisson_ratio)
        if not -1.0 < nu < 0.5:
            raise ParameterError(f"Poisson's ratio must lie in (-1, 0.5), got {nu!r}; "
                                 "PLA is about 0.35")
        if self.plane not in PLANES:
            raise ParameterError(f"plane must be 'stress' or 'strain', got {self.plane!r}")
        object.__setattr__(self, "youngs_modulus_mpa", e)
        object.__setattr__(self, "poisson_ratio", nu)

    @property
    def shear_modulus_mpa(self) -> float:
        r"""mu = E / (2 (1 + nu))."""
        return self.youngs_modulus_mpa / (2.0 * (1.0 + self.poisson_ratio))

    @property
    def lame_lambda_mpa(self) -> float:
        r"""The in-plane Lame constant of the 2D law.

        Plane strain: :math:`\lambda = E\nu/((1+\nu)(1-2\nu))`; plane stress:
        :math:`\bar\lambda = 2\lambda\mu/(\lambda + 2\mu) = E\nu/(1-\nu^2)`.
        """
        e, nu = self.youngs_modulus_mpa, self.poisson_ratio
        if self.plane == "strain":
            return e * nu / ((1.0 + nu) * (1.0 - 2.0 * nu))
        return e * nu / (1.0 - nu**2)

    @property
    def effective_modulus_mpa(self) -> float:
        """E* of contact mechanics: E (plane stress) or E / (1 - nu^2) (plane strain)."""
        e, nu = self.youngs_modulus_mpa, self.poisson_ratio
        return e if self.plane == "stress" else e / (1.0 - nu**2)

    @property
    def plane_modulus_mpa(self) -> float:
        """Uniaxial in-plane modulus of the 2D law (same as :attr:`effective_modulus_mpa`)."""
        return self.effective_modulus_mpa
