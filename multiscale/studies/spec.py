"""Study files (TOML) as validated, frozen specs.

A study names configurations (fills of the ring) and the loads applied to each: a
bulk ramp (cord or pressure, loading and unloading) and shear ramps at several
pressures. File layout; every key but ``configuration`` (with its ``name`` and
``fill``) is optional, and the defaults are the fields' defaults below (the only
place they are written)::

    title = "G/B vs P"
    figure = "Fig. 6"                 # free text: what the study reproduces
    seed = 1                          # master seed: imperfections and random fills
    realisations = { bulk = 10, shear = 5 }   # as-built realisations per configuration
    imperfection_mm = 0.3             # RMS imperfection of the ring as built (seeded)
    segment_length_mm = 10.0          # beam segments of the walls ("none": hinged bars)
    disk_clearance_mm = 0.3           # disks printed smaller by this
    wall_contact = true               # walls touch instead of passing through
    hinge_hubs = true                 # printed necks on free hubs (false: corner springs)
    hinge_at_neck = false             # necks at their printed place (false: at the node)
    force_tolerance_n = 1e-6
    [ring]                            # Ring parameters (multiscale.geometry.Ring)
    [stiffness]                       # calibration = "fem" (default) | "default" | "cal.json",
                                      # contact_law = "power" | "linear", E's, k_pp_n_per_mm, ...
    [friction]                        # Friction: mu (both) or mu_pp, mu_pw, substrate_mu,
                                      # rotation, infill, kappa, stick_mm; or friction = "none"
    [[configuration]]
    name = "7 particles"
    fill = "studies/packings/N7/packings.json:0"   # or "disk:44.5", "random:25", "empty"
    seed = 0                          # added to 1000 * the master seed
    shear = { unload = false }        # optional: this configuration's own settings
    realisations = { bulk = 5, shear = 2 }   # (bulk, shear and realisations)
    [bulk]                            # BulkSpec
    load = "cord"
    max_pressure_mpa = 0.07
    steps = 50
    [shear]                           # ShearSpec
    pressures_mpa = [0.005, 0.01, 0.02, 0.04, 0.06]
    force_window_n = [2.0, 10.0]
    [output]
    figures = ["bulk", "shear", "single_disk", "g_over_b"]

:func:`read_study` checks every value before anything runs (well under a second):
types, signs, non-empty lists, unknown and missing keys, force windows that are
reversed or hold fewer than two loading steps, shear pressures above the bulk
ramp, more shear than bulk realisations, unknown figure names, and configuration
names that are repeated or share a directory on disk. Errors are
:class:`multiscale.errors.ConfigError` naming the file, the key and the fix.
"""

from __future__ import annotations

import dataclasses
import hashlib
from dataclasses import dataclass, field, fields
from pathlib import Path

from multiscale._validate import dataclass_from_mapping
from multiscale.errors import ConfigError, MultiscaleError, ParameterError
from multiscale.geometry import DISK_CLEARANCE_MM, Ring
from multiscale.io.toml import read_toml
from multiscale.ring import Fill, Load, Stiffness, bulk_loads, shear_loads
from multiscale.ring.calibrated import StiffnessChoice
from multiscale.ring.friction import Friction
from multiscale.ring.ramp import MAX_SHEAR_DISPLACEMENT_MM
from multiscale.ring.structure import DEFAULT_IMPERFECTION_MM, DEFAULT_SEGMENT_MM, AsBuilt
from multiscale.studies._checks import flag, integer, number, number_list, slug, text

__all__ = [
    "FIGURES",
    "BulkSpec",
    "ConfigurationSpec",
    "OutputSpec",
    "RealisationsSpec",
    "ShearSpec",
    "StudySpec",
    "default_study",
    "read_study",
]

#: The figures a study can write (``[output] figures``), in the order written: the paper's
#: Figs. 3 (bulk), 4 (shear), 5 (one disk per cell: drawn when the study has such
#: configurations) and 6 (G/B).
FIGURES = ("bulk", "shear", "single_disk", "g_over_b")
#: Kinds of bulk load.
LOADS = ("cord", "pressure")


def _set(obj, name: str, value) -> None:
    object.__setattr__(obj, name, value)


@dataclass(frozen=True)
class BulkSpec:
    """The bulk ramp: ``0 -> max`` in ``steps`` equal steps (and back with ``unload``).

    Attributes
    ----------
    load : {"cord", "pressure"}
        A cord of tension up to :math:`T = P_{max} R h` (N), or hydrostatic pressure.
    max_pressure_mpa : float
        Largest pressure, MPa.
    steps : int
        Loading steps (>= 2: B is a local slope over at least 3 states).
    unload : bool
        Unload back to zero after the top.
    stability : bool
        Check every converged state for a negative curvature and leave it.
    """

    load: str = "cord"
    max_pressure_mpa: float = 0.07
    steps: int = 50
    unload: bool = True
    stability: bool = True

    def __post_init__(self):
        _set(self, "load", text("load", self.load, "cord", LOADS))
        _set(self, "max_pressure_mpa",
             number("max_pressure_mpa", self.max_pressure_mpa, 0.07, "MPa"))
        _set(self, "steps", integer("steps", self.steps, 2, 50))
        _set(self, "unload", flag("unload", self.unload))
        _set(self, "stability", flag("stability", self.stability))

    def loads(self, ring: Ring, through_mpa=()) -> list[Load]:
        """The loads of the ramp on ``ring`` (cord: :math:`T = P R h`, i.e. f = 1).

        ``through_mpa``: pressures the loading branch must pass through exactly (the
        shear pressures, so that every shear starts from a bulk state at its pressure);
        they are added to the equal steps (and to the unloading branch, mirrored).
        """
        scale = ring.outer_radius * ring.height if self.load == "cord" else 1.0
        return bulk_loads(self.max_pressure_mpa * scale, self.steps, self.unload,
                          kind=self.load, through=[p * scale for p in through_mpa])

    @property
    def n_states(self) -> int:
        """Load steps of the ramp, the unloaded start included."""
        return self.steps + 1 + (self.steps if self.unload else 0)


@dataclass(frozen=True)
class ShearSpec:
    """The shear ramps: force ``0 -> max_force_n`` (and back) at each pressure.

    Attributes
    ----------
    pressures_mpa : tuple of float
        Pressures of the shear ramps, MPa (> 0, distinct, on the bulk ramp).
    max_force_n : float
        Largest tangential force, N.
    steps : int
        Loading steps of each ramp.
    unload : bool
        Unload back to zero force.
    force_window_n : (float, float)
        ``(f_min, f_max)``, N: G is fitted to the loading steps with forces in it
        (at least two of them).
    stability : bool
        As :attr:`BulkSpec.stability`.
    max_displacement_mm : float
        Largest travel of the driven element, mm (a ring sliding on its sheet below
        ``max_force_n`` stops there).
    """

    pressures_mpa: tuple[float, ...] = (0.005, 0.01, 0.02, 0.04, 0.06)
    max_force_n: float = 12.0
    steps: int = 12
    unload: bool = True
    force_window_n: tuple[float, float] = (2.0, 10.0)
    stability: bool = True
    max_displacement_mm: float = MAX_SHEAR_DISPLACEMENT_MM

    def __post_init__(self):
        pressures = number_list("pressures_mpa", self.pressures_mpa, [0.01, 0.02], "MPa")
        if min(pressures) <= 0.0:
            raise ParameterError(f"pressures_mpa = {list(pressures)!r}: every pressure must be "
                                 "> 0 MPa, e.g. pressures_mpa = [0.01, 0.02]")
        names = [f"{p:g}" for p in pressures]
        repeated = sorted({n for n in names if names.count(n) > 1})
        if repeated:
            raise ParameterError(
                f"pressures_mpa = {list(pressures)!r}: {', '.join(repeated)} MPa given twice "
                "(as written to shear_P.csv); give each pressure once")
        _set(self, "pressures_mpa", pressures)
        _set(self, "max_force_n", number("max_force_n", self.max_force_n, 12.0, "N"))
        _set(self, "steps", integer("steps", self.steps, 1, 12))
        _set(self, "unload", flag("unload", self.unload))
        _set(self, "stability", flag("stability", self.stability))
        _set(self, "max_displacement_mm", number("max_displacement_mm",
                                                  self.max_displacement_mm, 10.0, "mm"))
        window = number_list("force_window_n", self.force_window_n, [2.0, 10.0], "N",
                             length=2)
        f_min, f_max = window
        if f_min < 0.0:
            raise ParameterError(f"force_window_n = {list(window)!r}: forces must be >= 0 N, "
                                 "e.g. force_window_n = [2.0, 10.0]")
        if f_min > f_max:
            raise ParameterError(f"force_window_n = {list(window)!r} is reversed: give "
                                 f"[f_min, f_max], force_window_n = [{f_max:g}, {f_min:g}]")
        if f_min == f_max:
            raise ParameterError(f"force_window_n = {list(window)!r} is empty: give "
                                 "f_min < f_max, e.g. force_window_n = [2.0, 10.0]")
        _set(self, "force_window_n", (f_min, f_max))
        inside = [f for f in self.loading_forces_n() if f_min <= f <= f_max]
        if len(inside) < 2:
            raise ParameterError(
                f"force_window_n = {list(window)!r} holds {len(inside)} of the loading forces "
                f"(0 to max_force_n = {self.max_force_n:g} N in steps = {self.steps} steps of "
                f"{self.max_force_n / self.steps:g} N); G is a straight-line fit and needs at "
                "least 2: widen the window, raise steps, or raise max_force_n")

    def loading_forces_n(self) -> list[float]:
        """The forces of the loading half of every shear ramp, N."""
        return [load.shear_force_n for load in shear_loads(0.0, self.max_force_n, self.steps,
                                                            unload=False)]

    def loads(self, pressure_mpa: float) -> list[Load]:
        """The loads of the shear ramp at ``pressure_mpa``."""
        return shear_loads(pressure_mpa, self.max_force_n, self.steps, self.unload)

    @property
    def n_states(self) -> int:
        """Load steps of one shear ramp, the unsheared start included."""
        return self.steps + 1 + (self.steps if self.unload else 0)


@dataclass(frozen=True)
class RealisationsSpec:
    """How many as-built realisations of a configuration are run (the paper: 10 bulk
    experiments, 5 shear experiments).

    Realisation ``k`` is the ring built with its own seed
    (:meth:`StudySpec.seed_of`); every realisation gets a bulk ramp, and the first
    ``shear`` of them are also sheared, each from its own bulk ramp.

    Attributes
    ----------
    bulk : int
        Realisations with a bulk ramp (>= 1).
    shear : int
        Realisations also sheared (1 <= shear <= bulk; default: 5, or all of them when
        there are fewer).
    """

    bulk: int = 10
    shear: int | None = None

    def __post_init__(self):
        _set(self, "bulk", integer("bulk", self.bulk, 1, 10))
        if self.shear is None:
            _set(self, "shear", min(5, self.bulk))
        _set(self, "shear", integer("shear", self.shear, 1, 5))
        if self.shear > self.bulk:
            raise ParameterError(
                f"realisations = {{ bulk = {self.bulk}, shear = {self.shear} }}: the shear "
                "realisations are the first ones of the bulk set, each sheared from its own "
                f"bulk ramp; give shear <= bulk, e.g. realisations = {{ bulk = "
                f"{self.shear}, shear = {self.shear} }}")


@dataclass(frozen=True)
class OutputSpec:
    """What a study writes besides its CSV, VTU and ``summary.md``: the figures (PNG)."""

    figures: tuple[str, ...] = FIGURES

    def __post_init__(self):
        value = self.figures
        if isinstance(value, str) or not isinstance(value, (list, tuple)):
            raise ParameterError(f"figures = {value!r}: give a list of figure names, e.g. "
                                 f"figures = {list(FIGURES)!r}")
        for name in value:
            if name not in FIGURES:
                raise ParameterError(f"figures = {list(value)!r}: unknown figure {name!r}; the "
                                     f"figures are {', '.join(map(repr, FIGURES))}")
        _set(self, "figures", tuple(dict.fromkeys(value)))


@dataclass(frozen=True)
class ConfigurationSpec:
    """One fill of a study, with its own bulk and shear settings (the study's, overridden).

    Attributes
    ----------
    name : str
        Shown in tables and figures; its :attr:`directory` holds the outputs.
    fill : str
        Short form of :meth:`multiscale.ring.Fill.parse`.
    seed : int
        Added to 1000 x the study's seed (:meth:`StudySpec.seed_of`).
    bulk, shear : BulkSpec, ShearSpec
    realisations : RealisationsSpec
    stiffness : StiffnessChoice or None
        This configuration's stiffness (its own ``stiffness`` table over the study's
        ``[stiffness]``, e.g. ``stiffness = { particle_youngs_modulus_mpa = 350 }`` for
        softer disks, each with its own cached FEM calibration); None: the study's.
    """

    name: str
    fill: str
    seed: int = 0
    bulk: BulkSpec = BulkSpec()
    shear: ShearSpec = ShearSpec()
    realisations: RealisationsSpec = RealisationsSpec()
    stiffness: StiffnessChoice | None = None

    def __post_init__(self):
        _set(self, "name", text("name", self.name, "7 particles"))
        if not self.directory:
            raise ParameterError(f"name = {self.name!r}: needs a letter or digit (it names "
                                 "the output directory)")
        text("fill", self.fill, "disk:45")
        try:
            Fill.parse(self.fill)
        except MultiscaleError as exc:
            message = str(exc)
            if repr(self.fill) not in message:
                message = f"fill = {self.fill!r}: {message}"
            raise ParameterError(message) from None
        _set(self, "seed", integer("seed", self.seed, 0, 0))
        top = self.bulk.max_pressure_mpa
        above = [p for p in self.shear.pressures_mpa if p > top]
        if above:
            raise ParameterError(
                f"shear pressures_mpa {', '.join(f'{p:g}' for p in above)} above the bulk "
                f"ramp's max_pressure_mpa = {top:g}: the shear starts from a state of the bulk "
                "ramp; raise [bulk] max_pressure_mpa or lower the pressures")

    @property
    def directory(self) -> str:
        """The name of the configuration's output directory (see :func:`_checks.slug`)."""
        return slug(self.name)


@dataclass(frozen=True, eq=False)
class StudySpec:
    """A validated study (see the module docstring); build with :func:`read_study`.

    Attributes
    ----------
    title : str
    configurations : tuple of ConfigurationSpec
        Non-empty, with distinct names and output directories.
    source : str
        The file (or what stood for it) named in messages.
    figure : str
    seed : int
        Master seed (>= 0).
    imperfection_mm : float
        RMS displacement of the stress-free ring's nodes as built, mm (>= 0); seeded by
        each configuration's seed (:class:`multiscale.ring.structure.AsBuilt`).
    segment_length_mm : float or None
        Beam segments of the walls (None: every wall one axial bond).
    disk_clearance_mm : float
        Disks printed smaller in diameter by this, mm.
    wall_contact : bool
        Walls touch each other.
    hinge_hubs : bool
        The hinges as printed (:attr:`multiscale.ring.structure.AsBuilt.hinge_hubs`).
    hinge_at_neck : bool
        The necks at their printed place
        (:attr:`multiscale.ring.structure.AsBuilt.hinge_at_neck`).
    force_tolerance_n : float
        Convergence of every relaxation: largest force below this, N.
    ring : Ring
    stiffness : StiffnessChoice
        How the stiffnesses are chosen (default: the cached FEM of the ring's parts),
        resolved for each configuration's fill when its model is built.
    bulk, shear : BulkSpec, ShearSpec
        The study's settings (each configuration holds its own, resolved).
    realisations : RealisationsSpec
        The study's ensemble sizes (each configuration holds its own, resolved).
    output : OutputSpec
    """

    title: str
    configurations: tuple[ConfigurationSpec, ...]
    source: str = "study"
    figure: str = ""
    seed: int = 0
    imperfection_mm: float = DEFAULT_IMPERFECTION_MM
    segment_length_mm: float | None = DEFAULT_SEGMENT_MM
    disk_clearance_mm: float = DISK_CLEARANCE_MM
    wall_contact: bool = True
    hinge_hubs: bool = True
    hinge_at_neck: bool = False
    force_tolerance_n: float = 1e-6
    ring: Ring = field(default_factory=Ring)
    stiffness: StiffnessChoice = StiffnessChoice()
    friction: Friction = Friction()
    bulk: BulkSpec = BulkSpec()
    shear: ShearSpec = ShearSpec()
    realisations: RealisationsSpec = RealisationsSpec()
    output: OutputSpec = OutputSpec()

    def __post_init__(self):
        _set(self, "title", text("title", self.title, "G/B vs P"))
        if not isinstance(self.figure, str):
            raise ParameterError(f"figure = {self.figure!r}: give a string, e.g. "
                                 "figure = 'Fig. 6'")
        _set(self, "seed", integer("seed", self.seed, 0, 1))
        _set(self, "imperfection_mm",
             number("imperfection_mm", self.imperfection_mm, 0.3, "mm", strict=False))
        if isinstance(self.segment_length_mm, str) and self.segment_length_mm == "none":
            _set(self, "segment_length_mm", None)
        if self.segment_length_mm is not None:
            _set(self, "segment_length_mm",
                 number("segment_length_mm", self.segment_length_mm, 10.0, "mm"))
        _set(self, "disk_clearance_mm",
             number("disk_clearance_mm", self.disk_clearance_mm, 0.3, "mm", strict=False))
        for name in ("wall_contact", "hinge_hubs", "hinge_at_neck"):
            if not isinstance(getattr(self, name), bool):
                raise ParameterError(f"{name} = {getattr(self, name)!r}: give true or false")
        _set(self, "force_tolerance_n",
             number("force_tolerance_n", self.force_tolerance_n, 1e-6, "N"))
        confs = tuple(self.configurations)
        if not confs:
            raise ParameterError("no [[configuration]]: add at least one, e.g. "
                                 "[[configuration]] name = 'one 45 mm disk' fill = 'disk:45'")
        by_directory: dict[str, str] = {}
        for conf in confs:
            other = by_directory.get(conf.directory)
            if other == conf.name:
                raise ParameterError(f"configuration name = {conf.name!r} given twice; give "
                                     "every configuration its own name")
            if other is not None:
                raise ParameterError(
                    f"configuration names {other!r} and {conf.name!r} both write to "
                    f"{conf.directory}/ (letters and digits kept, the rest '_', lower case); "
                    "rename one")
            by_directory[conf.directory] = conf.name
        _set(self, "configurations", confs)

    # ------------------------------------------------------------ building
    @classmethod
    def from_mapping(cls, data: dict, source: str = "study") -> StudySpec:
        """The spec of a study file's contents; errors name ``source``, the key and the fix."""
        if not isinstance(data, dict):
            raise ConfigError(f"{source}: expected a TOML table, got {type(data).__name__}")
        _known(data, _TOML_KEYS, source, "key")
        if "configuration" not in data:
            raise ConfigError(f"{source}: missing [[configuration]]: add at least one, e.g. "
                              "[[configuration]] with name = 'one 45 mm disk' and "
                              "fill = 'disk:45'")
        values = {k: v for k, v in data.items()
                  if k not in ("configuration", "ring", "stiffness", "bulk", "shear", "output",
                               "realisations", "friction")}
        bulk_table = _table(data.get("bulk", {}), f"{source} [bulk]")
        shear_table = _table(data.get("shear", {}), f"{source} [shear]")
        realisations_table = _table(data.get("realisations", {}), f"{source} realisations")
        values["realisations"] = dataclass_from_mapping(RealisationsSpec, realisations_table,
                                                        f"{source} realisations")
        values["bulk"] = dataclass_from_mapping(BulkSpec, bulk_table, f"{source} [bulk]")
        values["shear"] = dataclass_from_mapping(ShearSpec, shear_table, f"{source} [shear]")
        values["output"] = dataclass_from_mapping(
            OutputSpec, _table(data.get("output", {}), f"{source} [output]"),
            f"{source} [output]")
        values["ring"] = _ring(data.get("ring", {}), source)
        stiffness_table = _table(data.get("stiffness", {}), f"{source} [stiffness]")
        values["stiffness"] = _stiffness(stiffness_table, source)
        values["friction"] = _friction(data.get("friction", {}), source)
        confs = data["configuration"]
        if not isinstance(confs, list):
            raise ConfigError(f"{source}: configuration must be an array of tables: write "
                              "each as [[configuration]] (double brackets)")
        values["configurations"] = tuple(
            _configuration(c, i, source, bulk_table, shear_table, realisations_table,
                           stiffness_table)
            for i, c in enumerate(confs))
        values.setdefault("title", source)
        return _build(cls, {**values, "source": source}, source)

    def stiffness_of(self, conf: ConfigurationSpec) -> StiffnessChoice:
        """The configuration's stiffness choice: its own, else the study's."""
        return self.stiffness if conf.stiffness is None else conf.stiffness

    # --------------------------------------------------------------- sizes
    def seed_of(self, conf: ConfigurationSpec, realisation: int = 0) -> int:
        """The seed of realisation ``realisation`` of ``conf`` (its imperfections and
        random fill).

        Realisation 0: 1000 x the master seed + the configuration's own (the seed of
        the single realisation of before the ensembles, so its results are unchanged).
        Realisation k >= 1: the first 8 bytes of SHA-256 of ``"seed/own/k"`` as an
        integer below 2^62 (deterministic, the same on every machine and in every
        worker, and independent of the other realisations).
        """
        k = integer("realisation", realisation, 0, 0)
        if k == 0:
            return self.seed * 1000 + conf.seed
        digest = hashlib.sha256(f"{self.seed}/{conf.seed}/{k}".encode()).digest()
        return int.from_bytes(digest[:8], "big") >> 2

    def seeds_of(self, conf: ConfigurationSpec) -> tuple[int, ...]:
        """The seeds of every realisation of ``conf``, in order (bulk set)."""
        return tuple(self.seed_of(conf, k) for k in range(conf.realisations.bulk))

    def as_built(self, conf: ConfigurationSpec, realisation: int = 0) -> AsBuilt:
        """How realisation ``realisation`` of ``conf`` is built: the study's beams and
        clearance, the realisation's own seed."""
        return AsBuilt(self.segment_length_mm, self.imperfection_mm,
                       self.seed_of(conf, realisation), self.disk_clearance_mm,
                       self.wall_contact, self.hinge_hubs, self.hinge_at_neck)

    def n_ramps(self) -> int:
        """Ramps of the study: per realisation one bulk ramp, and one per shear pressure
        for the sheared realisations."""
        return sum(c.realisations.bulk + c.realisations.shear * len(c.shear.pressures_mpa)
                   for c in self.configurations)

    def n_load_steps(self) -> int:
        """Relaxations of the study (load steps of every ramp, and the pressurisations)."""
        return sum(realisation_load_steps(c, k) for c in self.configurations
                   for k in range(c.realisations.bulk))


def realisation_load_steps(conf: ConfigurationSpec, realisation: int) -> int:
    """Relaxations of realisation ``realisation`` of ``conf``: its bulk ramp, and its shear
    ramps (each with its pressurisation) if it is one of the sheared ones."""
    sheared = realisation < conf.realisations.shear
    return conf.bulk.n_states + sheared * len(conf.shear.pressures_mpa) * (conf.shear.n_states
                                                                            + 1)


def _known(data: dict, known, where: str, noun: str) -> None:
    unknown = sorted(set(data) - set(known))
    if unknown:
        raise ConfigError(f"{where}: unknown {noun}(s) {', '.join(map(repr, unknown))}; valid "
                          f"{noun}s are {', '.join(sorted(known))}")


def _table(value, where: str) -> dict:
    if not isinstance(value, dict):
        raise ConfigError(f"{where}: expected a TOML table (key = value lines under the "
                          f"header, or {{ ... }}), got {value!r}")
    return value


def _build(cls, values: dict, where: str):
    try:
        return cls(**values)
    except ParameterError as exc:
        raise ConfigError(f"{where}: {exc}") from None


def _configuration(data, index: int, source: str, bulk: dict, shear: dict,
                   realisations: dict, stiffness: dict) -> ConfigurationSpec:
    where = f"{source} [[configuration]] {index + 1}"
    data = _table(data, where)
    if isinstance(data.get("name"), str):
        where = f"{where} ({data['name']!r})"
    _known(data, [f.name for f in fields(ConfigurationSpec)], where, "key")
    for key, example in (("name", "'one 45 mm disk'"), ("fill", "'disk:45'")):
        if key not in data:
            raise ConfigError(f"{where}: missing key {key!r}: add {key} = {example}")
    values = dict(data)
    own_bulk = _table(data.get("bulk", {}), f"{where} bulk")
    own_shear = _table(data.get("shear", {}), f"{where} shear")
    values["bulk"] = dataclass_from_mapping(BulkSpec, bulk | own_bulk, f"{where} bulk")
    values["shear"] = dataclass_from_mapping(ShearSpec, shear | own_shear, f"{where} shear")
    own_realisations = _table(data.get("realisations", {}), f"{where} realisations")
    values["realisations"] = dataclass_from_mapping(
        RealisationsSpec, realisations | own_realisations, f"{where} realisations")
    if "stiffness" in data:
        own_stiffness = _table(data["stiffness"], f"{where} stiffness")
        values["stiffness"] = _stiffness(stiffness | own_stiffness, f"{where} stiffness")
    return _build(ConfigurationSpec, values, where)


def _ring(values, source: str) -> Ring:
    values = _table(values, f"{source} [ring]")
    try:
        return Ring.from_mapping(values)
    except MultiscaleError as exc:
        raise ConfigError(f"{source} [ring]: {exc}") from None


#: Keys of ``[stiffness]``: how the stiffnesses are chosen, then Stiffness fields set over them.
_CHOICE_KEYS = ("calibration", "contact_law", "particle_youngs_modulus_mpa",
                "wall_youngs_modulus_mpa", "allow_mismatch")
_STIFFNESS_KEYS = tuple(f.name for f in fields(Stiffness)
                        if f.name not in ("source", "calibration", "allow_mismatch")) + _CHOICE_KEYS


def _stiffness(values, source: str) -> StiffnessChoice:
    """``[stiffness]``: ``calibration = "fem" | "default" | "cal.json"``, ``contact_law``,
    the moduli, ``allow_mismatch``, and Stiffness fields that override the record."""
    where = f"{source} [stiffness]"
    values = dict(_table(values, where))
    _known(values, _STIFFNESS_KEYS, where, "key")
    choice = {k: values.pop(k) for k in _CHOICE_KEYS if k in values}
    try:
        if "calibration" in choice:
            text("calibration", choice["calibration"], "fem")
        if "contact_law" in choice:
            text("contact_law", choice["contact_law"], "power", ("power", "linear"))
        if "allow_mismatch" in choice:
            flag("allow_mismatch", choice["allow_mismatch"])
        for key in ("particle_youngs_modulus_mpa", "wall_youngs_modulus_mpa"):
            if key in choice:
                number(key, choice[key], 3500.0, "MPa")
        return StiffnessChoice(**choice, overrides=tuple(values.items()))
    except MultiscaleError as exc:
        raise ConfigError(f"{where}: {exc}") from None


_FRICTION_KEYS = tuple(f.name for f in fields(Friction)) + ("mu",)


def _friction(values, source: str) -> Friction:
    """``[friction]``: the fields of :class:`Friction` (``mu`` sets both coefficients), or
    ``friction = "none"`` for the frictionless ring."""
    where = f"{source} [friction]"
    if values == "none":
        return Friction.none()
    values = dict(_table(values, where))
    _known(values, _FRICTION_KEYS, where, "key")
    if "mu" in values:
        mu = values.pop("mu")
        values.setdefault("mu_pp", mu)
        values.setdefault("mu_pw", mu)
    try:
        for key, value in values.items():
            if key == "rotation":
                flag(key, value)
            else:
                number(key, value, 0.4, "", strict=False)
        return Friction(**values)
    except MultiscaleError as exc:
        raise ConfigError(f"{where}: {exc}") from None


_TOML_KEYS = tuple(f.name for f in fields(StudySpec)
                   if f.name not in ("configurations", "source")) + ("configuration",)


def read_study(path: str | Path) -> StudySpec:
    """The validated spec of a study file (TOML); raises :class:`ConfigError`."""
    return StudySpec.from_mapping(read_toml(path, what="study file"), source=str(path))


def default_study(fill: str = "studies/packings/N7/packings.json:0",
                  quick: bool = False, friction: Friction | None = None) -> StudySpec:
    """The main job: the 7-particle ring with friction, a 20-step cord ramp (up and down,
    through the shear pressures) and shear at 5 pressures (loading only: the G fit reads
    the loading branch; at most 2 mm of travel).

    A reduced ensemble (:data:`MAIN_JOB_REALISATIONS`: 2 realisations, both sheared,
    one task each on 2 workers). ``quick``: one realisation, 10 bulk steps and shear at
    2 pressures with 6 steps and 1 mm of travel (for tests). ``friction``: default
    :class:`Friction` (``Friction.none()``: the frictionless ring, ``run --frictionless``).
    """
    # the frictional ring slides on its sheet at about 0.5 N from 1-2 mm of travel on (the
    # loading ends on that plateau): 2 mm (a strain of about 0.014) covers the small-strain
    # G and keeps the job under 5 minutes
    shear = ShearSpec(pressures_mpa=(0.01, 0.02, 0.03, 0.045, 0.06), unload=False,
                      max_displacement_mm=2.0)
    bulk = BulkSpec(steps=20)
    realisations = MAIN_JOB_REALISATIONS
    if quick:
        bulk = dataclasses.replace(bulk, steps=10)
        shear = dataclasses.replace(shear, pressures_mpa=(0.03, 0.06), steps=6,
                                    max_displacement_mm=1.0)
        realisations = RealisationsSpec(1, 1)
    conf = _build(ConfigurationSpec, {"name": "7 particles", "fill": fill, "bulk": bulk,
                                      "shear": shear, "realisations": realisations}, "--fill")
    return StudySpec(title="7 particles per cell: bulk and shear (the main job)",
                     configurations=(conf,), source="default study", bulk=bulk, shear=shear,
                     realisations=realisations,
                     friction=Friction() if friction is None else friction)


#: The main job's ensemble (``multiscale run``): small, so that it stays under 5 minutes.
MAIN_JOB_REALISATIONS = RealisationsSpec(bulk=2, shear=2)
