r"""Calibration of the ring DEM from the virtual experiments (DESIGN.md section 5).

Over the range of contact forces the ring sees (default 1 to 50 N per contact)
the FEM force-approach curves are fitted with

- a linear spring :math:`F = k\delta`, the DEM's law, by least squares on the
  relative force error, :math:`k = \sum r_i / \sum r_i^2` with
  :math:`r_i = \delta_i/F_i`; its largest and RMS relative force errors
  :math:`|k\delta_i - F_i|/F_i` answer "is the linear-spring DEM valid?";
- a power law :math:`F = A\delta^n` (least squares in log-log).

The DEM's springs: ``k_pp`` from ``disk-disk`` (approach of the centres);
``k_pb`` from ``disk-wall`` (approach of the centre to the wall's centre-line,
a PLA wall); the rigid-plate value and the disk-disk value implied by the
plates (by symmetry two equal frictionless disks touch like a disk on a rigid
plane, so it equals the approach of one disk between plates) go into ``fit``.
``k_theta`` from :func:`~multiscale.fem.experiments.hinge_bend` (one printed hinge),
``k_s`` from :func:`~multiscale.fem.experiments.wall_pull`, and
``wall_axial_rigidity_n = k_s L``. Walls and hinges are those the export prints
(:class:`multiscale.geometry.Hinge`); the record carries the geometry and material it
was made for, so that it is refused for a ring or fill it does not match
(:func:`multiscale.calibration.check_applies`).
"""

from __future__ import annotations

import logging
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from multiscale._validate import (
    dataclass_from_mapping,
    finite_number,
    integer_at_least,
    nonnegative_length,
    positive,
)
from multiscale.calibration import PLA_POISSON, PLA_YOUNGS_MPA, Calibration
from multiscale.errors import ParameterError
from multiscale.fem.experiments import ContactSetup, contact_curve, hinge_bend, wall_pull
from multiscale.fem.materials import Material
from multiscale.geometry import Hinge, Ring
from multiscale.io.toml import read_toml

__all__ = ["CalibrationConfig", "CalibrationRun", "SpringFit", "fit_springs", "calibrate"]

log = logging.getLogger(__name__)


#: Units of the fields of :class:`CalibrationConfig` that must be > 0.
_UNITS = {
    "particle_youngs_modulus_mpa": "MPa", "wall_youngs_modulus_mpa": "MPa",
    "thickness_mm": "mm", "disk_diameter_mm": "mm", "wall_thickness_mm": "mm",
    "hinge_thickness_mm": "mm", "hinge_length_mm": "mm", "wall_length_mm": "mm",
    "force_min_n": "N", "force_max_n": "N", "hinge_max_rotation_rad": "rad",
    "hinge_fit_rotation_rad": "rad", "grading": "", "penalty": "",
}


@dataclass(frozen=True)
class CalibrationConfig:
    """What to calibrate for (mm, MPa, N). Every field can be set in a TOML file.

    ``thickness_mm`` is the parts' height. The hinge is ``hinge_thickness_mm``,
    ``hinge_length_mm``, ``hinge_fillet_radius_mm`` and ``hinge_offset_mm`` (None: the
    offset of the default ring with these walls and hinges); :meth:`for_ring` takes
    them from a ring.
    """

    particle_youngs_modulus_mpa: float = PLA_YOUNGS_MPA
    wall_youngs_modulus_mpa: float = PLA_YOUNGS_MPA
    poisson_ratio: float = PLA_POISSON
    plane: str = "stress"
    thickness_mm: float = 10.0
    disk_diameter_mm: float = 20.0
    wall_thickness_mm: float = 2.0
    hinge_thickness_mm: float = 0.6
    hinge_length_mm: float = 3.0
    hinge_fillet_radius_mm: float = 0.5
    hinge_offset_mm: float | None = None
    wall_length_mm: float = 20.0
    force_min_n: float = 1.0
    force_max_n: float = 50.0
    n_forces: int = 12
    hinge_max_rotation_rad: float = 0.3
    hinge_fit_rotation_rad: float = 0.1
    grading: float = 8.0
    penalty: float = 200.0

    def __post_init__(self):
        set_ = object.__setattr__
        for name, unit in _UNITS.items():
            set_(self, name, positive(name, getattr(self, name), unit))
        set_(self, "hinge_fillet_radius_mm", nonnegative_length(
            "hinge_fillet_radius_mm", self.hinge_fillet_radius_mm))
        if self.hinge_offset_mm is None:
            ring = Ring(wall_thickness=self.wall_thickness_mm,
                        hinge_thickness=self.hinge_thickness_mm,
                        hinge_length=self.hinge_length_mm,
                        hinge_fillet_radius=self.hinge_fillet_radius_mm)
            set_(self, "hinge_offset_mm", ring.hinge.offset_mm)
        set_(self, "hinge_offset_mm", nonnegative_length("hinge_offset_mm",
                                                         self.hinge_offset_mm))
        set_(self, "n_forces", integer_at_least("n_forces", self.n_forces, 3))
        finite_number("poisson_ratio", self.poisson_ratio)
        if self.force_min_n >= self.force_max_n:
            raise ParameterError(f"force_min_n ({self.force_min_n} N) must be below "
                                 f"force_max_n ({self.force_max_n} N)")
        if self.hinge_thickness_mm > self.wall_thickness_mm:
            raise ParameterError(f"hinge_thickness_mm {self.hinge_thickness_mm:g} is thicker "
                                 f"than the wall ({self.wall_thickness_mm:g} mm)")
        Material(self.particle_youngs_modulus_mpa, self.poisson_ratio, self.plane)  # validates
        self.hinge.wall_outline(self.wall_thickness_mm, self.wall_length_mm)  # fits the wall

    @classmethod
    def for_ring(cls, ring: Ring, disk_diameter_mm: float, **values) -> CalibrationConfig:
        """The configuration of ``ring``'s walls, hinge and height and of its disks."""
        hinge = ring.hinge
        return cls(**({"disk_diameter_mm": disk_diameter_mm,
                       "wall_thickness_mm": ring.wall_thickness, "thickness_mm": ring.height,
                       "hinge_thickness_mm": hinge.thickness_mm,
                       "hinge_length_mm": hinge.length_mm,
                       "hinge_fillet_radius_mm": hinge.fillet_radius_mm,
                       "hinge_offset_mm": hinge.offset_mm} | values))

    @property
    def hinge(self) -> Hinge:
        return Hinge(self.hinge_thickness_mm, self.hinge_length_mm, self.hinge_fillet_radius_mm,
                     self.hinge_offset_mm)

    @property
    def particle(self) -> Material:
        return Material(self.particle_youngs_modulus_mpa, self.poisson_ratio, self.plane)

    @property
    def wall(self) -> Material:
        return Material(self.wall_youngs_modulus_mpa, self.poisson_ratio, self.plane)

    @property
    def forces_n(self) -> np.ndarray:
        return np.geomspace(self.force_min_n, self.force_max_n, self.n_forces)

    def setup(self, case: str) -> ContactSetup:
        return ContactSetup(case=case, diameter_mm=self.disk_diameter_mm,
                            thickness_mm=self.thickness_mm, particle=self.particle,
                            wall=self.wall, wall_thickness_mm=self.wall_thickness_mm,
                            wall_length_mm=self.wall_length_mm, hinge=self.hinge,
                            grading=self.grading, penalty=self.penalty)

    @classmethod
    def from_toml(cls, path, **values) -> CalibrationConfig:
        """Read the fields from ``path`` (top level or a ``[calibration]`` table);
        ``values`` override the file's."""
        data = read_toml(path)
        data = data.get("calibration", data)
        if isinstance(data, dict):
            data = data | values
        return dataclass_from_mapping(cls, data, f"config file {str(Path(path))!r}")


@dataclass(frozen=True)
class SpringFit:
    """Linear spring and power law fitted to one force-approach curve."""

    force_n: np.ndarray
    approach_mm: np.ndarray
    k_n_per_mm: float
    max_rel_error: float
    rms_rel_error: float
    power_prefactor: float
    power_exponent: float
    power_max_rel_error: float
    power_rms_rel_error: float

    def summary(self) -> dict:
        out = {k: v for k, v in asdict(self).items() if k not in ("force_n", "approach_mm")}
        return {k: float(v) for k, v in out.items()}


def fit_springs(force_n, approach_mm) -> SpringFit:
    r"""Fit :math:`F = k\delta` (relative least squares) and :math:`F = A\delta^n` (log-log)."""
    force = np.asarray(force_n, float)
    approach = np.asarray(approach_mm, float)
    if np.any(approach <= 0) or np.any(force <= 0):
        raise ParameterError("force and approach must be positive to fit springs")
    ratio = approach / force
    k = float(ratio.sum() / (ratio**2).sum())
    rel = np.abs(k * approach - force) / force
    exponent, log_a = np.polyfit(np.log(approach), np.log(force), 1)
    power = np.exp(log_a) * approach**exponent
    rel_power = np.abs(power - force) / force
    return SpringFit(force, approach, k, float(rel.max()), float(np.sqrt(np.mean(rel**2))),
                     float(np.exp(log_a)), float(exponent), float(rel_power.max()),
                     float(np.sqrt(np.mean(rel_power**2))))


@dataclass(frozen=True, eq=False)
class CalibrationRun:
    """The calibration record and the curves it came from."""

    calibration: Calibration
    curves: dict
    fits: dict
    hinge: object
    wall: object


def calibrate(config: CalibrationConfig | None = None, mesh_dir=None, progress: bool = False
              ) -> CalibrationRun:
    """Run the five virtual experiments and fit the DEM's stiffnesses.

    Returns a :class:`CalibrationRun`; its ``calibration`` has ``source="fem"``.
    """
    config = CalibrationConfig() if config is None else config
    forces = config.forces_n
    curves = {}
    for case in ("disk-plates", "disk-disk", "disk-wall"):
        log.info("calibration: %s", case)
        curves[case] = contact_curve(config.setup(case), forces, mesh_dir=mesh_dir,
                                     progress=progress)
    plates = curves["disk-plates"]
    # per-contact overlaps of the DEM springs
    fits = {"disk-plates (rigid plate)": fit_springs(forces, plates.approach_mm / 2.0),
            "disk-disk": fit_springs(forces, curves["disk-disk"].approach_mm),
            "disk-wall": fit_springs(forces, curves["disk-wall"].approach_mm)}
    hinge = hinge_bend(config.wall, config.thickness_mm, config.wall_thickness_mm,
                       config.hinge, config.hinge_max_rotation_rad,
                       fit_rotation_rad=config.hinge_fit_rotation_rad, mesh_dir=mesh_dir,
                       progress=progress)
    wall = wall_pull(config.wall, config.thickness_mm, config.wall_length_mm,
                     config.wall_thickness_mm, config.hinge, mesh_dir=mesh_dir)
    e_w, h = config.wall_youngs_modulus_mpa, config.thickness_mm
    fit_record = {
        "force_range_n": [config.force_min_n, config.force_max_n],
        "n_forces": config.n_forces,
        "linear_spring_errors": {case: {"max_rel_error": f.max_rel_error,
                                        "rms_rel_error": f.rms_rel_error}
                                 for case, f in fits.items()},
        "contacts": {case: f.summary() for case, f in fits.items()},
        "k_pb_rigid_plate_n_per_mm": fits["disk-plates (rigid plate)"].k_n_per_mm,
        "k_pp_from_plates_n_per_mm": fit_springs(forces, plates.approach_mm).k_n_per_mm,
        "hertz_half_width_max_rel_error": {
            case: float(np.max(np.abs(c.half_width_mm / c.hertz_half_width_mm - 1.0)))
            for case, c in curves.items()},
        "hinge": {"fit_rotation_rad": [0.0, config.hinge_fit_rotation_rad],
                  "max_rotation_rad": config.hinge_max_rotation_rad, "law": hinge.parameters["law"],
                  "beam_formula_nmm_per_rad": config.hinge.beam_stiffness(
                      config.wall_thickness_mm, e_w, h),
                  "secant_at_max_rotation_nmm_per_rad": float(hinge.load[-1]
                                                              / hinge.displacement[-1])},
        "wall": {"length_mm": config.wall_length_mm,
                 "max_extension_mm": float(wall.displacement[-1]),
                 "bar_formula_n_per_mm": e_w * config.wall_thickness_mm * h
                 / config.wall_length_mm},
        "mesh": {"grading": config.grading, "penalty": config.penalty,
                 "contact_size_mm": {c: v.contact_size_mm for c, v in curves.items()},
                 "nodes": {c: int(v.n_nodes) for c, v in curves.items()}},
        "method": "FEM (multiscale.fem), linear elasticity, penalty contact; neo-Hookean hinge "
                  "as printed (filleted neck at the hinge offset from the node)",
    }
    calibration = Calibration(
        particle_youngs_modulus_mpa=config.particle_youngs_modulus_mpa,
        wall_youngs_modulus_mpa=config.wall_youngs_modulus_mpa,
        poisson_ratio=config.poisson_ratio, thickness_mm=config.thickness_mm,
        plane=config.plane, disk_diameter_mm=config.disk_diameter_mm,
        wall_thickness_mm=config.wall_thickness_mm,
        hinge_thickness_mm=config.hinge_thickness_mm, hinge_length_mm=config.hinge_length_mm,
        hinge_fillet_radius_mm=config.hinge_fillet_radius_mm,
        hinge_offset_mm=config.hinge_offset_mm,
        k_pp_n_per_mm=fits["disk-disk"].k_n_per_mm, k_pb_n_per_mm=fits["disk-wall"].k_n_per_mm,
        k_theta_nmm_per_rad=hinge.stiffness, wall_axial_rigidity_n=wall.stiffness
        * config.wall_length_mm, k_s_n_per_mm=wall.stiffness,
        k_s_length_mm=config.wall_length_mm, fit=fit_record, source="fem")
    return CalibrationRun(calibration, curves, fits, hinge, wall)
