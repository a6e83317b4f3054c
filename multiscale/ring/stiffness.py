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
             ("wall_axial_rigidity_n", "N"), ("youngs_modulus_mpa", "MPa"))


@dataclass(frozen=True)
class Stiffness:
    """Stiffnesses of the ring DEM (mm, N).

    Attributes
    ----------
    k_pp_n_per_mm, k_pb_n_per_mm : float
        Contact stiffness disk-disk and disk-wall (force per overlap).
    k_theta_nmm_per_rad : float
        Rotational stiffness of every cell corner (0: free hinges).
    wall_axial_rigidity_n : float
        E A of the walls; bond b has ``k_b = E A / L_b``.
    wall_n_per_mm : float or None
        If given, one axial stiffness for every bond instead of ``E A / L``.
    youngs_modulus_mpa : float
        The particles' E, by which pressures and moduli are normalised.
    alpha : float
        Contact exponent (2: linear springs, 5/2: Hertz).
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
        alpha = finite_number("alpha", self.alpha)
        if alpha <= 1.0:
            raise ParameterError(f"alpha must be > 1, got {alpha!r}")

    @classmethod
    def from_calibration(cls, calibration: Calibration, source: str | None = None,
                         allow_mismatch: bool = False, **overrides) -> Stiffness:
        """The stiffnesses of a calibration record; keyword overrides (not None) win."""
        values = dict(
            calibration=calibration, allow_mismatch=bool(allow_mismatch),
            k_pp_n_per_mm=calibration.k_pp_n_per_mm, k_pb_n_per_mm=calibration.k_pb_n_per_mm,
            k_theta_nmm_per_rad=calibration.k_theta_nmm_per_rad,
            wall_axial_rigidity_n=calibration.wall_axial_rigidity_n,
            youngs_modulus_mpa=calibration.particle_youngs_modulus_mpa,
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

    def bond_stiffness(self, lengths_mm) -> np.ndarray:
        """Axial stiffness of bonds of the given rest lengths, N/mm."""
        lengths = np.asarray(lengths_mm, dtype=float)
        if self.wall_n_per_mm is not None:
            return np.full_like(lengths, self.wall_n_per_mm)
        return self.wall_axial_rigidity_n / lengths

    def to_dict(self) -> dict:
        """Plain data of the stiffnesses (the record they came from is named by ``source``)."""
        out = asdict(self)
        del out["calibration"], out["allow_mismatch"]
        return out

    @classmethod
    def from_dict(cls, data: dict) -> Stiffness:
        """The inverse of :meth:`to_dict`; unknown keys raise :class:`ConfigError`."""
        return dataclass_from_mapping(cls, data, "stiffness record", error=ConfigError)
