"""The calibration record: stiffnesses that the ring DEM reads (DESIGN.md section 5).

The FEM (``multiscale calibrate``) writes it from virtual experiments on the
deformable PLA parts; until one is given, :meth:`Calibration.default` gives
closed-form estimates, documented field by field. Units: mm, N, MPa.

JSON layout (all keys required except ``fit`` and ``source``)::

    {
      "particle_youngs_modulus_mpa": 3500.0, "wall_youngs_modulus_mpa": 3500.0,
      "poisson_ratio": 0.35, "thickness_mm": 10.0, "plane": "stress",
      "disk_diameter_mm": 20.0, "wall_thickness_mm": 2.0,
      "hinge_thickness_mm": 0.6, "hinge_length_mm": 3.0,
      "k_pp_n_per_mm": ..., "k_pb_n_per_mm": ..., "k_theta_nmm_per_rad": ...,
      "wall_axial_rigidity_n": ..., "k_s_n_per_mm": ..., "k_s_length_mm": ...,
      "fit": {...}, "source": "default" | "fem"
    }
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from pathlib import Path

from multiscale._validate import dataclass_from_mapping, finite_number, positive_length
from multiscale.errors import ParameterError
from multiscale.io.json import read_json, write_json_atomic

__all__ = ["PLA_POISSON", "PLA_YOUNGS_MPA", "Calibration", "write_json_atomic"]

#: Young's modulus of solid printed PLA, MPa (typical datasheet value for FDM PLA,
#: e.g. Prusament PLA: 2.2-3.5 GPa; the upper end for 100 % infill along the raster).
PLA_YOUNGS_MPA = 3500.0
#: Poisson's ratio of PLA.
PLA_POISSON = 0.35

_POSITIVE = (
    "particle_youngs_modulus_mpa", "wall_youngs_modulus_mpa", "thickness_mm",
    "disk_diameter_mm", "wall_thickness_mm", "hinge_thickness_mm", "hinge_length_mm",
    "k_pp_n_per_mm", "k_pb_n_per_mm", "wall_axial_rigidity_n", "k_s_n_per_mm", "k_s_length_mm",
)


@dataclass(frozen=True)
class Calibration:
    """Stiffnesses of the ring DEM and the material behind them.

    Attributes
    ----------
    particle_youngs_modulus_mpa : float
        E of the disks; pressures and moduli are reported over it.
    wall_youngs_modulus_mpa : float
        E of the walls and hinges.
    poisson_ratio : float
    thickness_mm : float
        Out-of-plane height h of the parts.
    plane : str
        ``"stress"`` or ``"strain"`` (2D idealisation used by the FEM).
    disk_diameter_mm, wall_thickness_mm, hinge_thickness_mm, hinge_length_mm : float
        Geometry the stiffnesses were computed for.
    k_pp_n_per_mm, k_pb_n_per_mm : float
        Linear contact stiffness disk-disk and disk-wall (force / approach).
        The DEM's energy scales are ``eps = k sigma^2`` (disk-disk, sigma = sum of
        radii) and ``eps = k R^2`` (disk-wall).
    k_theta_nmm_per_rad : float
        Rotational stiffness of one hinge (moment / rotation).
    wall_axial_rigidity_n : float
        E A of a wall (N); the axial stiffness of a wall of length L is ``E A / L``.
    k_s_n_per_mm, k_s_length_mm : float
        Axial stiffness of a wall of the given length (the FEM's pulled wall).
    fit : dict
        Fit ranges and errors (FEM calibration), free-form.
    source : str
        ``"default"`` (closed forms) or ``"fem"``.
    """

    particle_youngs_modulus_mpa: float = PLA_YOUNGS_MPA
    wall_youngs_modulus_mpa: float = PLA_YOUNGS_MPA
    poisson_ratio: float = PLA_POISSON
    thickness_mm: float = 10.0
    plane: str = "stress"
    disk_diameter_mm: float = 20.0
    wall_thickness_mm: float = 2.0
    hinge_thickness_mm: float = 0.6
    hinge_length_mm: float = 3.0
    k_pp_n_per_mm: float = 1.0
    k_pb_n_per_mm: float = 1.0
    k_theta_nmm_per_rad: float = 0.0
    wall_axial_rigidity_n: float = 1.0
    k_s_n_per_mm: float = 1.0
    k_s_length_mm: float = 1.0
    fit: dict = field(default_factory=dict)
    source: str = "default"

    def __post_init__(self):
        for name in _POSITIVE:
            object.__setattr__(self, name, positive_length(name, getattr(self, name),
                                                           ParameterError))
        nu = finite_number("poisson_ratio", self.poisson_ratio)
        if not -1.0 < nu < 0.5:
            raise ParameterError(f"poisson_ratio must lie in (-1, 0.5), got {nu!r}")
        k_theta = finite_number("k_theta_nmm_per_rad", self.k_theta_nmm_per_rad)
        if k_theta < 0.0:
            raise ParameterError(f"k_theta_nmm_per_rad must be >= 0, got {k_theta!r}")
        if self.plane not in ("stress", "strain"):
            raise ParameterError(f"plane must be 'stress' or 'strain', got {self.plane!r}")

    @property
    def effective_modulus_mpa(self) -> float:
        """E* of the particles: E (plane stress) or E / (1 - nu^2) (plane strain)."""
        e = self.particle_youngs_modulus_mpa
        return e if self.plane == "stress" else e / (1.0 - self.poisson_ratio**2)

    def wall_stiffness(self, length_mm: float) -> float:
        """Axial stiffness E A / L (N/mm) of a wall of the given length."""
        return self.wall_axial_rigidity_n / length_mm

    @classmethod
    def default(cls, particle_youngs_modulus_mpa: float = PLA_YOUNGS_MPA,
                disk_diameter_mm: float = 20.0, **overrides) -> Calibration:
        """Closed-form estimates for PLA parts of the default geometry.

        - hinge: a flexure of thickness t_h, length L_h and height h bends as a
          beam, ``k_theta = E h t_h^3 / (12 L_h)``;
        - wall: ``E A = E t h`` and ``k_s = E A / L``;
        - contact: the line contact of two elastic cylinders has no constant
          stiffness; the estimate is the secant stiffness at 10 N from the
          diametral compression of a disk (radius R, height h) between two rigid
          plates, ``delta = (2 P'/(pi E*)) (2 ln(4R/a) - 1)`` with
          ``a^2 = 4 P' R/(pi E*)`` and ``P' = F/h`` (Johnson, Contact Mechanics,
          1985, section 5.6; the FEM, ``multiscale contact --case disk-plates``,
          agrees within 0.5 % from 1 to 50 N). Each plate contact takes half of
          it, ``k_pb = 2 F / delta``; two equal frictionless disks touch like a
          disk on a rigid plane, so their centres approach by ``delta``,
          ``k_pp = F / delta``. The disk-wall value is for a rigid wall (a PLA
          wall is softer). Run ``multiscale calibrate`` for the FEM values.
        """
        base = cls(particle_youngs_modulus_mpa=particle_youngs_modulus_mpa,
                   disk_diameter_mm=disk_diameter_mm)
        values = asdict(base) | overrides
        e_w = values["wall_youngs_modulus_mpa"]
        h = values["thickness_mm"]
        t = values["wall_thickness_mm"]
        t_h, l_h = values["hinge_thickness_mm"], values["hinge_length_mm"]
        values["k_theta_nmm_per_rad"] = overrides.get(
            "k_theta_nmm_per_rad", e_w * h * t_h**3 / (12.0 * l_h))
        values["wall_axial_rigidity_n"] = overrides.get("wall_axial_rigidity_n", e_w * t * h)
        values["k_s_length_mm"] = overrides.get("k_s_length_mm", 20.0)
        values["k_s_n_per_mm"] = overrides.get(
            "k_s_n_per_mm", values["wall_axial_rigidity_n"] / values["k_s_length_mm"])
        probe = cls(**{k: v for k, v in values.items() if k not in ("k_pp_n_per_mm",
                                                                     "k_pb_n_per_mm")})
        e_star = probe.effective_modulus_mpa
        radius = values["disk_diameter_mm"] / 2.0
        force = 10.0
        p_line = force / h
        a = math.sqrt(4.0 * p_line * radius / (math.pi * e_star))
        approach_flat = 2.0 * p_line / (math.pi * e_star) * (2.0 * math.log(4.0 * radius / a) - 1.0)
        values["k_pb_n_per_mm"] = overrides.get("k_pb_n_per_mm", 2.0 * force / approach_flat)
        values["k_pp_n_per_mm"] = overrides.get("k_pp_n_per_mm", force / approach_flat)
        values["fit"] = overrides.get("fit", {"method": "closed-form estimates", "force_n": force})
        return cls(**values)

    # ------------------------------------------------------------------- files
    def to_dict(self) -> dict:
        return asdict(self)

    def to_json(self, path: str | Path) -> Path:
        """Write the record to ``path`` (atomically)."""
        return write_json_atomic(path, self.to_dict())

    @classmethod
    def from_dict(cls, data: dict, source: str = "calibration record") -> Calibration:
        return dataclass_from_mapping(cls, data, source)

    @classmethod
    def from_json(cls, path: str | Path) -> Calibration:
        """Read a record; a missing or malformed file raises :class:`ConfigError`."""
        data = read_json(path, "calibration file", "'multiscale calibrate --out FILE'")
        return cls.from_dict(data, source=f"calibration file {str(Path(path))!r}")
