r"""The ring DEM's stiffnesses from the FEM of its own parts, cached (DESIGN.md sections 3, 5).

What is calibrated, and from which virtual experiment
-----------------------------------------------------
:func:`multiscale.fem.calibrate.calibrate` runs, for the ring's walls (thickness
t, height h), its printed hinge and the fill's disk diameter D, with the disks'
and the walls' Young's moduli E_p and E_w (plane stress by default):

- **contacts** — the force-approach curves F(delta) of a disk pressed on a disk
  (approach of the centres) and on a PLA wall (approach of the centre to the
  wall's centre-line), for forces 1 to 50 N per contact. A line contact has no
  constant stiffness: its approach grows as :math:`\delta \sim (F/\pi E h)
  (2\ln(4R/a) - 1)` with :math:`a \sim \sqrt{F R / E h}` (Johnson 1985, 5.6),
  so the FEM curve is fitted both with a linear spring :math:`F = k\delta` and
  with a power law :math:`F = A\delta^n` (n ~ 1.1; the power law reproduces the
  FEM within about 1-2 %, the linear spring within 15-25 %);
- **hinges** — the moment-rotation of one printed flexure neck (neo-Hookean),
  :math:`k_\theta` the secant up to 0.1 rad;
- **walls** — a wall pulled between its two necks, :math:`k_s`; the walls' axial
  law is the prismatic bar :math:`L/(E_w t h)` in series with a *neck
  compliance* :math:`c = (1/k_s - L_s/(E_w t h))/2` at each end
  (:meth:`Stiffness.from_calibration`).

The DEM's contact law is :math:`F = k\,\delta^{\alpha - 1}`
(:class:`~multiscale.ring.stiffness.Stiffness`), so ``contact_law="power"`` maps
the fit :math:`F = A\delta^n` to ``k = A`` (N/mm^n) and ``alpha = n + 1``, for
disk-disk (``k_pp``, ``alpha``) and disk-wall (``k_pb``, ``alpha_pb``) apart;
``contact_law="linear"`` takes the linear springs (``alpha = 2``). Wall-wall
contact stays a linear penalty: with the power law it is given the disk-wall
linear spring (N/mm) explicitly, since ``k_pb`` is then a prefactor.

The disk diameter used is the fill's mean: the line contact's stiffness depends
on R only through the logarithm above, so a 10 % spread of diameters moves k by
under 1 %. An empty ring uses :data:`EMPTY_RING_DISK_DIAMETER_MM` (its contacts
are unused).

Cache
-----
A calibration takes a few seconds; its record (:class:`multiscale.calibration.Calibration`,
the JSON of ``multiscale calibrate --out``, so a cached file can be passed to
``--calibration``) is kept under :func:`calibration_cache_dir`, one file per
configuration, named by a hash of every field of the
:class:`~multiscale.fem.calibrate.CalibrationConfig` together with
:data:`RECIPE_VERSION` and the mesh recipe's version. Writes are atomic; a cache
file that cannot be read is recomputed (with a warning), and a cache directory
that cannot be written only costs the recomputation next time: the cache never
fails a run.
"""

from __future__ import annotations

import hashlib
import json
import logging
import os
import time
import warnings
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from multiscale.calibration import DISK_DIAMETER_RTOL, PLA_YOUNGS_MPA, Calibration
from multiscale.errors import ConfigError, MultiscaleError, ParameterError
from multiscale.ring.stiffness import Stiffness

__all__ = ["CALIBRATIONS", "CONTACT_LAWS", "EMPTY_RING_DISK_DIAMETER_MM", "RECIPE_VERSION",
           "StiffnessChoice", "calibration_cache_dir", "calibration_cache_path",
           "fem_calibration"]

log = logging.getLogger(__name__)

#: Version of the FEM calibration recipe: bump it when :func:`calibrate` or its
#: experiments change what they compute, so that cached records are remade.
RECIPE_VERSION = 1
#: Disk diameter (mm) calibrated for a ring without disks (its contacts are unused).
EMPTY_RING_DISK_DIAMETER_MM = 20.0
#: The named choices of ``StiffnessChoice.calibration`` (anything else is a record file).
CALIBRATIONS = ("fem", "default")
#: The contact laws of ``StiffnessChoice.contact_law``.
CONTACT_LAWS = ("power", "linear")


# ------------------------------------------------------------------ the cache
def calibration_cache_dir(cache_dir: str | Path | None = None) -> Path:
    """Where calibration records are cached: ``calibrations/`` under ``cache_dir``, else
    under ``$MULTISCALE_CACHE_DIR``, else ``$XDG_CACHE_HOME/multiscale``, else
    ``~/.cache/multiscale`` (the folder that also holds the meshes)."""
    root = cache_dir if cache_dir is not None else os.environ.get("MULTISCALE_CACHE_DIR")
    if not root:
        xdg = os.environ.get("XDG_CACHE_HOME")
        root = Path(xdg) / "multiscale" if xdg else Path.home() / ".cache" / "multiscale"
    return Path(root).expanduser() / "calibrations"


def _key(config) -> str:
    from multiscale.fem import meshing

    text = json.dumps({"recipe_version": RECIPE_VERSION,
                       "mesh_recipe_version": meshing.RECIPE_VERSION,
                       "config": asdict(config)}, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def calibration_cache_path(config, cache_dir: str | Path | None = None) -> Path:
    """The cache file of a :class:`~multiscale.fem.calibrate.CalibrationConfig`."""
    name = f"calibration-D{config.disk_diameter_mm:.6g}mm-{_key(config)}.json"
    return calibration_cache_dir(cache_dir) / name


def _read_cached(path: Path, config) -> Calibration | None:
    """The cached record, or None (missing; unreadable or not this config: warned)."""
    if not path.exists():
        return None
    try:
        record = Calibration.from_json(path)
        made = record.made_for()
        for name, value in made.items():
            want = getattr(config, name)
            if value != want:
                raise ConfigError(f"it was made for {name} = {value!r}, not {want!r}")
    except MultiscaleError as exc:
        message = f"cached FEM calibration {str(path)!r} cannot be used ({exc}); recomputing it"
        log.warning(message)
        warnings.warn(message, stacklevel=3)
        return None
    return record


def _write_cached(path: Path, record: Calibration) -> bool:
    try:
        record.to_json(path)
    except OSError as exc:
        message = (f"cannot write the FEM calibration cache {str(path)!r} ({exc}); going on "
                   "without caching it (set MULTISCALE_CACHE_DIR to a writable folder)")
        log.warning(message)
        warnings.warn(message, stacklevel=3)
        return False
    return True


def _cached_calibration(config, cache_dir=None, progress: bool = False
                        ) -> tuple[Calibration, Path | None, bool]:
    """``(record, cache file or None if not written, hit)``."""
    from multiscale.fem import calibrate as fem

    path = calibration_cache_path(config, cache_dir)
    start = time.perf_counter()
    record = _read_cached(path, config)
    if record is not None:
        log.info("FEM calibration for D = %.4g mm: cached in %s (read in %.3f s)",
                 config.disk_diameter_mm, path, time.perf_counter() - start)
        return record, path, True
    log.info("FEM calibration for D = %.4g mm: computing (about 10 s), to be cached in %s",
             config.disk_diameter_mm, path)
    record = fem.calibrate(config, progress=progress).calibration
    written = _write_cached(path, record)
    log.info("FEM calibration for D = %.4g mm: done in %.1f s%s", config.disk_diameter_mm,
             time.perf_counter() - start, f", cached in {path}" if written else " (not cached)")
    return record, path if written else None, False


def fem_calibration(ring, disk_diameter_mm: float,
                    particle_youngs_modulus_mpa: float = PLA_YOUNGS_MPA,
                    wall_youngs_modulus_mpa: float = PLA_YOUNGS_MPA,
                    cache_dir: str | Path | None = None, progress: bool = False) -> Calibration:
    """The FEM calibration record of ``ring``'s parts and disks of ``disk_diameter_mm``.

    Runs :func:`multiscale.fem.calibrate.calibrate` for
    ``CalibrationConfig.for_ring(ring, disk_diameter_mm, ...)`` (a few seconds) unless the
    cache (:func:`calibration_cache_dir`, see the module docstring) holds its record.

    Parameters
    ----------
    ring : multiscale.geometry.Ring
        Its walls, hinge and height are calibrated.
    disk_diameter_mm : float
    particle_youngs_modulus_mpa, wall_youngs_modulus_mpa : float
        E of the disks and of the walls and hinges, MPa.
    cache_dir : path, optional
        Root of the cache (default ``$MULTISCALE_CACHE_DIR`` or the user's cache).
    progress : bool
        Show the FEM's progress on a miss.

    Raises
    ------
    ParameterError
        for values the FEM cannot be set up with (the config's own checks).
    """
    return _cached_calibration(_config(ring, disk_diameter_mm, particle_youngs_modulus_mpa,
                                       wall_youngs_modulus_mpa), cache_dir, progress)[0]


def _config(ring, disk_diameter_mm, particle_youngs_modulus_mpa, wall_youngs_modulus_mpa):
    from multiscale.fem.calibrate import CalibrationConfig

    return CalibrationConfig.for_ring(ring, disk_diameter_mm,
                                      particle_youngs_modulus_mpa=particle_youngs_modulus_mpa,
                                      wall_youngs_modulus_mpa=wall_youngs_modulus_mpa)


# ---------------------------------------------------------------- the choice
#: Stiffness fields an override may set (``source`` and the record are not values).
_OVERRIDABLE = tuple(f for f in Stiffness.__dataclass_fields__
                     if f not in ("source", "calibration", "allow_mismatch"))


@dataclass(frozen=True)
class StiffnessChoice:
    """How a model's stiffnesses are chosen; :meth:`resolve` them once the fill is known.

    Attributes
    ----------
    calibration : str
        ``"fem"`` (default): the cached FEM calibration of the ring's own parts
        (:func:`fem_calibration`); ``"default"``: the closed forms
        (:meth:`Stiffness.default`); anything else: the path of a calibration
        record (JSON, ``multiscale calibrate --out``; :meth:`Stiffness.from_file`,
        checked against the ring and the fill unless ``allow_mismatch``).
    contact_law : str
        ``"power"`` (default): the FEM's fitted power law :math:`F = A\\delta^n` is
        the contact law, ``k = A``, ``alpha = n + 1`` (disk-disk and disk-wall
        apart); ``"linear"``: the fitted linear springs (``alpha = 2``). The closed
        forms (``calibration="default"``) have no power law: ``"power"`` then falls
        back to linear springs, said in an INFO log (so that ``--calibration
        default`` works without also ``--contact-law linear``), and so does a record
        file without the power fit.
    particle_youngs_modulus_mpa, wall_youngs_modulus_mpa : float
        E of the disks and of the walls, MPa, for ``"fem"``. Default: solid PLA
        (:data:`~multiscale.calibration.PLA_YOUNGS_MPA`). The paper's parts were
        printed at 20 % infill, but the stiffness of these line contacts is set
        mostly by the solid perimeter shells of the print, so the solid value is
        the default and the infill's lower effective E is a parameter (issue
        "particle stiffness"). A record file or the closed forms carry their own E.
    allow_mismatch : bool
        Apply a record file made for other disks, walls or hinges, with a warning.
    overrides : tuple of (str, value)
        :class:`Stiffness` fields set last, over the record (``--k-theta 0``, ...).
        With the power law, ``k_pp_n_per_mm`` / ``k_pb_n_per_mm`` are power-law
        prefactors (N/mm^(alpha-1)): overriding one needs the matching exponent
        (``alpha`` / ``alpha_pb``) too, or ``contact_law="linear"``.
    """

    calibration: str = "fem"
    contact_law: str = "power"
    particle_youngs_modulus_mpa: float = PLA_YOUNGS_MPA
    wall_youngs_modulus_mpa: float = PLA_YOUNGS_MPA
    allow_mismatch: bool = False
    overrides: tuple = ()

    def __post_init__(self):
        from multiscale._validate import positive

        if not isinstance(self.calibration, str | os.PathLike) or not str(self.calibration):
            raise ConfigError(f"calibration = {self.calibration!r}: give 'fem' (the FEM of the "
                              "ring's parts), 'default' (closed forms) or a record file "
                              "'cal.json'")
        calibration = str(self.calibration)
        if calibration not in CALIBRATIONS and not Path(calibration).is_file():
            raise ConfigError(
                f"calibration = {calibration!r} is neither 'fem', 'default' nor an existing "
                "file: give 'fem' (the FEM of the ring's parts, cached), 'default' (closed "
                "forms) or the path of a record written by 'multiscale calibrate --out FILE'")
        object.__setattr__(self, "calibration", calibration)
        if self.contact_law not in CONTACT_LAWS:
            raise ParameterError(f"contact_law = {self.contact_law!r}: give 'power' (the FEM's "
                                 "F = A delta^n) or 'linear' (linear springs)")
        for name in ("particle_youngs_modulus_mpa", "wall_youngs_modulus_mpa"):
            object.__setattr__(self, name, positive(name, getattr(self, name), "MPa"))
        if not isinstance(self.allow_mismatch, bool):
            raise ParameterError(f"allow_mismatch = {self.allow_mismatch!r}: give true or false")
        overrides = self.overrides.items() if isinstance(self.overrides, dict) else self.overrides
        try:
            pairs = tuple((str(k), v) for k, v in overrides)
        except (TypeError, ValueError):
            raise ParameterError(f"overrides = {self.overrides!r}: give (field, value) pairs, "
                                 "e.g. (('k_theta_nmm_per_rad', 0.0),)") from None
        for name, _ in pairs:
            if name not in _OVERRIDABLE:
                raise ParameterError(f"override {name!r} is not a stiffness; valid ones are "
                                     f"{', '.join(_OVERRIDABLE)}")
        object.__setattr__(self, "overrides", pairs)
        Stiffness.default(**{k: v for k, v in pairs if v is not None})  # checks the values
        if calibration == "fem" and self.contact_law == "power":
            self._check_power_overrides()

    def _check_power_overrides(self) -> None:
        given = {k for k, v in self.overrides if v is not None}
        for k, exponent in (("k_pp_n_per_mm", "alpha"), ("k_pb_n_per_mm", "alpha_pb")):
            if k in given and exponent not in given:
                raise ParameterError(
                    f"{k} overrides the prefactor A of the FEM's power law F = A delta^n "
                    f"(N/mm^n), not a linear spring: for a linear spring use contact_law = "
                    f"'linear' (--contact-law linear), or set {exponent} too")

    # ------------------------------------------------------------- resolve
    def resolve(self, ring, disk_diameters_mm=()) -> Stiffness:
        """The :class:`Stiffness` of this choice for ``ring`` and the fill's disks.

        Parameters
        ----------
        ring : multiscale.geometry.Ring
        disk_diameters_mm : (D,) array_like
            Every disk's diameter, mm; their mean, rounded to 1e-6 mm, is calibrated
            for (an empty fill: :data:`EMPTY_RING_DISK_DIAMETER_MM`).

        Returns
        -------
        Stiffness
            ``source`` says where it came from: ``"fem (cached: PATH)"`` or the record's
            path, then the contact law and the overrides; ``"default"`` for the closed
            forms (as :meth:`Stiffness.default`).
        """
        diameters = np.asarray(disk_diameters_mm, dtype=float).ravel()
        if diameters.size and not (np.all(np.isfinite(diameters)) and np.all(diameters > 0)):
            raise ParameterError(f"disk diameters must be finite and > 0 mm, got "
                                 f"{diameters[~(np.isfinite(diameters) & (diameters > 0))][:3]}")
        # rounded to 1e-6 mm, so that the order of the disks cannot change the cache key
        mean = round(float(diameters.mean()), 6) if diameters.size \
            else EMPTY_RING_DISK_DIAMETER_MM
        overrides = {k: v for k, v in self.overrides if v is not None}
        law = self.contact_law
        if self.calibration == "default":
            if law == "power":
                log.info("stiffness: the closed forms (calibration 'default') have no power "
                         "law; the contacts are linear springs")
            return Stiffness.default(**overrides)  # as before: source "default"
        if self.calibration == "fem":
            config = _config(ring, mean, self.particle_youngs_modulus_mpa,
                             self.wall_youngs_modulus_mpa)
            record, path, _ = _cached_calibration(config)
            where = f"fem (cached: {path})" if path else "fem (not cached)"
            spread = float(np.max(np.abs(diameters / mean - 1.0))) if diameters.size else 0.0
            stiffness = Stiffness.from_calibration(record, source=where,
                                                   **_contact_law(record, law, overrides))
            if spread > DISK_DIAMETER_RTOL:
                # the record is this ring's and the fill's mean diameter: nothing to check
                log.info("stiffness: the fill's diameters spread by up to %.1f %% about their "
                         "mean %.4g mm, calibrated for the mean (line contacts: k moves as "
                         "1/ln R, under %.1f %%)", 100 * spread, mean, 100 * spread / 10.0)
                stiffness = stiffness.without_record()
            return _with_source(stiffness, where, law, overrides)
        record = Calibration.from_json(self.calibration)
        if law == "power" and _power_fit(record) is None:
            log.info("stiffness: calibration record %r has no power-law fit (fit.contacts, "
                     "e.g. closed forms); its contacts are linear springs", self.calibration)
            law = "linear"
        if law == "power":
            self._check_power_overrides()
        stiffness = Stiffness.from_calibration(record, source=self.calibration,
                                               allow_mismatch=self.allow_mismatch,
                                               **_contact_law(record, law, overrides))
        return _with_source(stiffness, self.calibration, law, overrides)

    # ---------------------------------------------------------------- data
    def to_dict(self) -> dict:
        """Plain data of the choice (for records and study keys)."""
        out = asdict(self)
        out["overrides"] = {k: v for k, v in self.overrides}
        return out


def _power_fit(record: Calibration) -> dict | None:
    contacts = record.fit.get("contacts") if isinstance(record.fit, dict) else None
    try:
        return {case: (float(contacts[case]["power_prefactor"]),
                       float(contacts[case]["power_exponent"]))
                for case in ("disk-disk", "disk-wall")}
    except (KeyError, TypeError, ValueError):
        return None


def _contact_law(record: Calibration, law: str, overrides: dict) -> dict:
    """The Stiffness values of the contact law, the overrides over them."""
    if law == "linear":
        values = {"k_pp_n_per_mm": record.k_pp_n_per_mm, "k_pb_n_per_mm": record.k_pb_n_per_mm,
                  "alpha": 2.0, "alpha_pb": None}
    else:
        fit = _power_fit(record)
        (a_pp, n_pp), (a_pb, n_pb) = fit["disk-disk"], fit["disk-wall"]
        # wall-wall contact stays a linear penalty: the disk-wall spring in N/mm
        values = {"k_pp_n_per_mm": a_pp, "alpha": n_pp + 1.0, "k_pb_n_per_mm": a_pb,
                  "alpha_pb": n_pb + 1.0, "wall_contact_n_per_mm": record.k_pb_n_per_mm}
    return values | overrides


def _with_source(stiffness: Stiffness, where: str, law: str, overrides: dict) -> Stiffness:
    from dataclasses import replace

    text = f"{where}, {law} contacts"
    if overrides:
        text += ", " + ", ".join(f"{k} = {v:g}" if isinstance(v, int | float) else f"{k} = {v}"
                                 for k, v in overrides.items())
    return replace(stiffness, source=text)
