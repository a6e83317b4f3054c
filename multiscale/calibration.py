"""The calibration record: stiffnesses that the ring DEM reads (DESIGN.md section 5).

The FEM (``multiscale calibrate``) writes it from virtual experiments on the
deformable PLA parts; until one is given, :meth:`Calibration.default` gives
closed-form estimates, documented field by field. Units: mm, N, MPa.

A record carries the geometry and material it was made for (the disk diameter,
the wall thickness, the hinge, the height, E, nu, plane stress or strain):
:func:`check_applies` refuses to apply it to a ring or a fill it does not match,
and a file without them (made before they were recorded) is refused with the
command that remakes it.

JSON layout (all keys required except ``fit`` and ``source``)::

    {
      "particle_youngs_modulus_mpa": 3500.0, "wall_youngs_modulus_mpa": 3500.0,
      "poisson_ratio": 0.35, "thickness_mm": 10.0, "plane": "stress",
      "disk_diameter_mm": 20.0, "wall_thickness_mm": 2.0,
      "hinge_thickness_mm": 0.6, "hinge_length_mm": 3.0,
      "hinge_fillet_radius_mm": 0.5, "hinge_offset_mm": 2.277,
      "k_pp_n_per_mm": ..., "k_pb_n_per_mm": ..., "k_theta_nmm_per_rad": ...,
      "wall_axial_rigidity_n": ..., "k_s_n_per_mm": ..., "k_s_length_mm": ...,
      "fit": {...}, "source": "default" | "fem"
    }
"""

from __future__ import annotations

import math
import warnings
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path

import numpy as np

from multiscale._validate import (
    dataclass_from_mapping,
    finite_number,
    nonnegative_length,
    positive,
)
from multiscale.errors import ConfigError, ParameterError
from multiscale.geometry.hinge import Hinge
from multiscale.io.json import read_json, write_json_atomic

__all__ = ["DISK_DIAMETER_RTOL", "MADE_FOR", "PLA_POISSON", "PLA_YOUNGS_MPA", "Calibration",
           "check_applies", "write_json_atomic"]

#: Young's modulus of solid printed PLA, MPa (typical datasheet value for FDM PLA,
#: e.g. Prusament PLA: 2.2-3.5 GPa; the upper end for 100 % infill along the raster).
PLA_YOUNGS_MPA = 3500.0
#: Poisson's ratio of PLA.
PLA_POISSON = 0.35

#: Fields that must be > 0, with their units.
_POSITIVE = {
    "particle_youngs_modulus_mpa": "MPa", "wall_youngs_modulus_mpa": "MPa",
    "thickness_mm": "mm", "disk_diameter_mm": "mm", "wall_thickness_mm": "mm",
    "hinge_thickness_mm": "mm", "hinge_length_mm": "mm", "k_pp_n_per_mm": "N/mm",
    "k_pb_n_per_mm": "N/mm", "wall_axial_rigidity_n": "N", "k_s_n_per_mm": "N/mm",
    "k_s_length_mm": "mm",
}

#: What a record was made for: the keys a record file must have.
MADE_FOR = (
    "particle_youngs_modulus_mpa", "wall_youngs_modulus_mpa", "poisson_ratio", "plane",
    "thickness_mm", "disk_diameter_mm", "wall_thickness_mm", "hinge_thickness_mm",
    "hinge_length_mm", "hinge_fillet_radius_mm", "hinge_offset_mm",
)

#: Relative tolerance on the disk diameter: the line contact's compliance goes as
#: 2 ln(4R/a) - 1 with a ~ sqrt(R) (Johnson 1985, 5.6), so 1 % in D moves k by under 0.1 %.
DISK_DIAMETER_RTOL = 0.01
#: Tolerance on the walls, the hinge and the height (mm): the same design values.
_LENGTH_ATOL_MM = 1e-6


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
    disk_diameter_mm, wall_thickness_mm : float
        Geometry the stiffnesses were computed for.
    hinge_thickness_mm, hinge_length_mm, hinge_fillet_radius_mm, hinge_offset_mm : float
        The hinge they were computed for (:class:`multiscale.geometry.Hinge`).
    k_pp_n_per_mm, k_pb_n_per_mm : float
        Linear contact stiffness disk-disk and disk-wall (force / approach).
        The DEM's energy scales are ``eps = k sigma^2`` (disk-disk, sigma = sum of
        radii) and ``eps = k R^2`` (disk-wall).
    k_theta_nmm_per_rad : float
        Rotational stiffness of one hinge (moment / rotation about the neck's centre).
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
    hinge_fillet_radius_mm: float = 0.5
    hinge_offset_mm: float = 2.277
    k_pp_n_per_mm: float = 1.0
    k_pb_n_per_mm: float = 1.0
    k_theta_nmm_per_rad: float = 0.0
    wall_axial_rigidity_n: float = 1.0
    k_s_n_per_mm: float = 1.0
    k_s_length_mm: float = 1.0
    fit: dict = field(default_factory=dict)
    source: str = "default"

    def __post_init__(self):
        for name, unit in _POSITIVE.items():
            object.__setattr__(self, name, positive(name, getattr(self, name), unit))
        for name in ("hinge_fillet_radius_mm", "hinge_offset_mm"):
            object.__setattr__(self, name, nonnegative_length(name, getattr(self, name)))
        nu = finite_number("poisson_ratio", self.poisson_ratio)
        if not -1.0 < nu < 0.5:
            raise ParameterError(f"poisson_ratio must lie in (-1, 0.5), got {nu!r}")
        k_theta = finite_number("k_theta_nmm_per_rad", self.k_theta_nmm_per_rad)
        if k_theta < 0.0:
            raise ParameterError(f"k_theta_nmm_per_rad must be >= 0, got {k_theta!r}")
        if self.plane not in ("stress", "strain"):
            raise ParameterError(f"plane must be 'stress' or 'strain', got {self.plane!r}")

    @property
    def hinge(self) -> Hinge:
        """The hinge the record was made for."""
        return Hinge(self.hinge_thickness_mm, self.hinge_length_mm, self.hinge_fillet_radius_mm,
                     self.hinge_offset_mm)

    def made_for(self) -> dict:
        """The geometry and material of the record, by key of :data:`MADE_FOR`."""
        return {k: getattr(self, k) for k in MADE_FOR}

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
    def from_dict(cls, data: dict, source: str = "calibration record",
                  remake: str = "multiscale calibrate --out FILE") -> Calibration:
        """A record from its mapping; every key of :data:`MADE_FOR` is required.

        Raises
        ------
        ConfigError
            for an unknown key, a bad value, or a record without the geometry and
            material it was made for (``remake`` is the command that writes a new one).
        """
        known = {f.name for f in fields(cls)}
        if isinstance(data, dict) and not set(data) - known:
            missing = [k for k in MADE_FOR if k not in data]
            if missing:
                raise ConfigError(
                    f"{source} does not say what it was made for (no {', '.join(missing)}): it "
                    "comes from before records carried their geometry, material and printed "
                    f"hinge, and cannot be checked against a ring; remake it with '{remake}' "
                    "(with --disk-diameter, --wall-thickness, ... of your ring)")
        return dataclass_from_mapping(cls, data, source)

    @classmethod
    def from_json(cls, path: str | Path) -> Calibration:
        """Read a record; a missing or malformed file raises :class:`ConfigError`."""
        data = read_json(path, "calibration file", "'multiscale calibrate --out FILE'")
        return cls.from_dict(data, source=f"calibration file {str(Path(path))!r}",
                             remake=f"multiscale calibrate --out {path}")


def _close(a: float, b: float) -> bool:
    return abs(a - b) <= _LENGTH_ATOL_MM + 1e-9 * abs(b)


def check_applies(record: Calibration | None, ring, disk_diameters=(), *,
                  allow_mismatch: bool = False) -> list[str]:
    """Refuse to apply ``record`` to a ring or a fill it was not made for.

    Compares the record's walls (thickness), height and hinge (thickness, length,
    fillet, offset) with ``ring``'s (a :class:`multiscale.geometry.Ring`), and its
    disk diameter with every diameter in ``disk_diameters`` (mm, within
    :data:`DISK_DIAMETER_RTOL`). ``record=None`` (no record: the closed-form
    defaults) always applies.

    Returns
    -------
    list of str
        The mismatches (empty when the record applies).

    Raises
    ------
    ConfigError
        naming each mismatch and the ``multiscale calibrate`` command that makes a
        record that applies, unless ``allow_mismatch`` (then a warning says the same).
    """
    if record is None:
        return []
    found: list[tuple[str, str]] = []  # (what differs, the calibrate option that fixes it)
    hinge = ring.hinge
    pairs = [("walls", "mm thick", record.wall_thickness_mm, ring.wall_thickness,
              "--wall-thickness"),
             ("parts", "mm high", record.thickness_mm, ring.height, "--height"),
             ("hinge necks", "mm thick", record.hinge_thickness_mm, hinge.thickness_mm,
              "--hinge-thickness"),
             ("hinge necks", "mm long", record.hinge_length_mm, hinge.length_mm,
              "--hinge-length"),
             ("hinge fillets of", "mm", record.hinge_fillet_radius_mm, hinge.fillet_radius_mm,
              "--hinge-fillet"),
             ("hinges", "mm from the node", record.hinge_offset_mm, hinge.offset_mm,
              "--hinge-offset")]
    for what, unit, made, has, option in pairs:
        if not _close(made, has):
            found.append((f"calibration made for {what} {made:g} {unit}, the ring has "
                          f"{has:g} {unit}", f"{option} {has:g}"))
    d = np.unique(np.round(np.asarray(disk_diameters, dtype=float).ravel(), 9))
    off = d[np.abs(d / record.disk_diameter_mm - 1.0) > DISK_DIAMETER_RTOL]
    if off.size:
        listed = ", ".join(f"{x:.1f}" for x in off)
        found.append((f"calibration made for {record.disk_diameter_mm:.1f} mm disks, the fill "
                      f"has {listed} mm disks", f"--disk-diameter {float(np.mean(d)):.4g}"))
    if not found:
        return []
    text = (f"{'; '.join(f for f, _ in found)}; run 'multiscale calibrate "
            f"{' '.join(o for _, o in found)} --out FILE' or pass allow_mismatch=True "
            "(--allow-calibration-mismatch)")
    if not allow_mismatch:
        raise ConfigError(text)
    warnings.warn(f"applying a calibration record that does not match: {text}", stacklevel=2)
    return [f for f, _ in found]
