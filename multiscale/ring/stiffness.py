"""The stiffnesses of the ring model: contacts, corner hinges and wall bonds (mm, N)."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

import numpy as np

from multiscale._validate import dataclass_from_mapping, finite_number, positive
from multiscale.calibration import PLA_YOUNGS_MPA, Calibration
from multiscale.errors import ConfigError, ParameterError

__all__ = ["Stiffness"]

#: The positive fields and their units, as named in error messages.
_POSITIVE = (("k_pp_n_per_mm", "N/mm"), ("k_pb_n_per_mm", "N/mm"),
             ("wall_axial_rigidity_n", "N"), ("youngs_modulus_mpa", "MPa"),
             ("wall_youngs_modulus_mpa", "MPa"))


@dataclass(frozen=True)
class Stiffness:
    """Stiffnesses of the ring DEM (mm, N).

    Attributes
    ----------
    k_pp_n_per_mm, k_pb_n_per_mm : float
        Contact law disk-disk and disk-wall, ``F = k delta^(alpha - 1)`` (delta the
        overlap, mm): the stiffness (N/mm) of a linear spring (``alpha = 2``), the
        prefactor (N/mm^(alpha-1)) of the FEM's power law otherwise.
    k_theta_nmm_per_rad : float
        Rotational stiffness of every cell corner (0: free hinges).
    wall_axial_rigidity_n : float
        E A of the walls; bond b has ``k_b = E A / L_b``.
    wall_n_per_mm : float or None
        If given, one axial stiffness for every bond instead of ``E A / L``.
    youngs_modulus_mpa : float
        The particles' E, by which pressures and moduli are normalised.
    alpha : float
        Exponent of the contact potential ``U ~ delta^alpha`` disk-disk (2: linear
        springs, 5/2: Hertz; the FEM's power law ``F ~ delta^n`` has ``alpha = n + 1``).
    alpha_pb : float or None
        The same for disk-wall contacts (None: ``alpha``).
    wall_youngs_modulus_mpa : float
        E of the walls: their bending rigidity is ``E_w h t^3 / 12``.
    neck_compliance_mm_per_n : float
        Axial compliance of one hinge neck, mm/N: every wall has one at each end, in
        series with its prismatic part ``L / (E A)`` (from the FEM's pulled wall,
        ``(1/k_s - L_s/(E_w t h)) / 2``; 0: walls prismatic to their nodes).
    wall_contact_n_per_mm : float or None
        Penalty stiffness of wall-wall contact (force per overlap of the two faces);
        None: ``k_pb``, a PLA face on a PLA face as stiff as a disk on a wall.
    source : str
        Where the values came from (``"default"``, a file path, ``"parameters"``).
    calibration : Calibration or None
        The record they came from (None for the closed-form defaults and plain values);
        :meth:`RingModel.build` checks that it applies to the ring and the fill.
    allow_mismatch : bool
        Apply the record to a ring or fill it does not match, with a warning.
    """

    k_pp_n_per_mm: float
    k_pb_n_per_mm: float
    k_theta_nmm_per_rad: float
    wall_axial_rigidity_n: float
    wall_n_per_mm: float | None = None
    youngs_modulus_mpa: float = PLA_YOUNGS_MPA
    alpha: float = 2.0
    alpha_pb: float | None = None
    wall_youngs_modulus_mpa: float = PLA_YOUNGS_MPA
    wall_contact_n_per_mm: float | None = None
    neck_compliance_mm_per_n: float = 0.0
    source: str = "parameters"
    calibration: Calibration | None = field(default=None, repr=False, compare=False)
    allow_mismatch: bool = field(default=False, repr=False, compare=False)

    def __post_init__(self):
        for name, unit in _POSITIVE:
            object.__setattr__(self, name, positive(name, getattr(self, name), unit))
        k = finite_number("k_theta_nmm_per_rad", self.k_theta_nmm_per_rad)
        if k < 0.0:
            raise ParameterError(f"k_theta_nmm_per_rad must be >= 0 N mm/rad (0: free hinges), "
                                 f"got {k!r}")
        object.__setattr__(self, "k_theta_nmm_per_rad", k)
        if self.wall_n_per_mm is not None:
            object.__setattr__(self, "wall_n_per_mm",
                               positive("wall_n_per_mm", self.wall_n_per_mm, "N/mm"))
        for name in ("alpha", "alpha_pb"):
            value = getattr(self, name)
            if value is None:
                continue
            value = finite_number(name, value)
            if value <= 1.0:
                raise ParameterError(f"{name} must be > 1 (2: linear springs), got {value!r}")
            object.__setattr__(self, name, value)
        c = finite_number("neck_compliance_mm_per_n", self.neck_compliance_mm_per_n)
        if c < 0.0:
            raise ParameterError(f"neck_compliance_mm_per_n must be >= 0 mm/N, got {c!r}")
        object.__setattr__(self, "neck_compliance_mm_per_n", c)
        if self.wall_contact_n_per_mm is not None:
            object.__setattr__(self, "wall_contact_n_per_mm",
                               positive("wall_contact_n_per_mm", self.wall_contact_n_per_mm,
                                        "N/mm"))

    @property
    def disk_wall_alpha(self) -> float:
        """Exponent of the disk-wall contact potential."""
        return self.alpha if self.alpha_pb is None else self.alpha_pb

    @property
    def k_ww_n_per_mm(self) -> float:
        """Penalty stiffness of wall-wall contact, N/mm."""
        return self.k_pb_n_per_mm if self.wall_contact_n_per_mm is None \
            else self.wall_contact_n_per_mm

    def bending_rigidity_nmm2(self, wall_thickness_mm: float, height_mm: float) -> float:
        """E_w I of a wall, ``E_w h t^3 / 12``, N mm^2."""
        return self.wall_youngs_modulus_mpa * height_mm * wall_thickness_mm**3 / 12.0

    @classmethod
    def from_calibration(cls, calibration: Calibration, source: str | None = None,
                         allow_mismatch: bool = False, **overrides) -> Stiffness:
        """The stiffnesses of a calibration record; keyword overrides (not None) win."""
        c = calibration
        bar = c.wall_youngs_modulus_mpa * c.wall_thickness_mm * c.thickness_mm  # E_w t h
        # the pulled wall (length L_s, a neck at each end): 1/k_s = L_s/(E_w t h) + 2 c_neck
        neck = max(0.0, 0.5 * (1.0 / c.k_s_n_per_mm - c.k_s_length_mm / bar))
        if neck < 1e-9 * c.k_s_length_mm / bar:  # a record of prismatic walls (closed forms)
            neck, bar = 0.0, c.wall_axial_rigidity_n
        values = dict(
            calibration=calibration, allow_mismatch=bool(allow_mismatch),
            k_pp_n_per_mm=calibration.k_pp_n_per_mm, k_pb_n_per_mm=calibration.k_pb_n_per_mm,
            k_theta_nmm_per_rad=calibration.k_theta_nmm_per_rad,
            wall_axial_rigidity_n=bar, neck_compliance_mm_per_n=neck,
            youngs_modulus_mpa=calibration.particle_youngs_modulus_mpa,
            wall_youngs_modulus_mpa=calibration.wall_youngs_modulus_mpa,
            source=source or calibration.source,
        )
        values.update({k: v for k, v in overrides.items() if v is not None})
        return dataclass_from_mapping(cls, values, "stiffness overrides", error=ParameterError)

    @classmethod
    def default(cls, **overrides) -> Stiffness:
        """:meth:`multiscale.calibration.Calibration.default` (closed-form PLA estimates)."""
        return cls.from_calibration(Calibration.default(), source="default",
                                    **overrides).without_record()

    def without_record(self) -> Stiffness:
        """A copy that carries no calibration record (nothing to check)."""
        return replace(self, calibration=None, allow_mismatch=False)

    @classmethod
    def from_file(cls, path: str | Path, allow_mismatch: bool = False, **overrides) -> Stiffness:
        """The stiffnesses of a calibration record file (JSON, written by the FEM)."""
        return cls.from_calibration(Calibration.from_json(path), source=str(path),
                                    allow_mismatch=allow_mismatch, **overrides)

    def bond_stiffness(self, lengths_mm, necks=0) -> np.ndarray:
        """Axial stiffness of bonds of the given rest lengths, N/mm.

        ``necks`` (per bond, 0, 1 or 2): hinge necks in series with the bond, each of
        compliance :attr:`neck_compliance_mm_per_n`.
        """
        lengths = np.asarray(lengths_mm, dtype=float)
        if self.wall_n_per_mm is not None:
            return np.full_like(lengths, self.wall_n_per_mm)
        k = self.wall_axial_rigidity_n / lengths
        necks = np.asarray(necks, dtype=float) * self.neck_compliance_mm_per_n
        return np.where(necks > 0.0, 1.0 / (1.0 / k + necks), k)

    def to_dict(self) -> dict:
        """Plain data of the stiffnesses (the record they came from is named by ``source``)."""
        out = asdict(self)
        del out["calibration"], out["allow_mismatch"]
        return out

    @classmethod
    def from_dict(cls, data: dict) -> Stiffness:
        """The inverse of :meth:`to_dict`; unknown keys raise :class:`ConfigError`."""
        return dataclass_from_mapping(cls, data, "stiffness record", error=ConfigError)
