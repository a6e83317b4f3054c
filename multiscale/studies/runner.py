"""Studies of the ring under load: read a study file (TOML), run it, write its results.

A study names configurations (fills) and the loads applied to each: a bulk ramp
(pressure or cord, loading and unloading) and shear ramps at several pressures.
For every configuration it measures B along the bulk ramp, G in the force
window of every shear ramp, and G/B, all normalised by the particles' E
(:mod:`multiscale.measure`). File layout (all keys optional but ``configuration``)::

    title = "G/B vs P"
    seed = 1                          # master seed: imperfections and random fills
    imperfection_mm = 1e-3            # random displacement of the wall nodes at the start
                                      # of the bulk ramp and of every shear ramp (seeded)
    force_tolerance_n = 1e-6
    [ring]                            # Ring parameters
    [stiffness]                       # calibration = "cal.json", or k_pp_n_per_mm, ...
    [[configuration]]
    name = "7 particles"
    fill = "studies/packings/N7/packings.json:0"   # or "disk:44.5", "random:25"
    shear = { unload = false }        # optional: this configuration's own settings
    [bulk]
    load = "cord"                     # or "pressure"
    max_pressure_mpa = 0.07           # cord: T_max = P_max R h
    steps = 50
    unload = true
    stability = true                  # check every step for a negative curvature and leave it
    [shear]
    pressures_mpa = [0.005, 0.01, 0.02, 0.04, 0.06]
    max_force_n = 12.0
    steps = 12
    unload = true
    force_window_n = [2.0, 10.0]
    stability = true
    [output]
    figures = ["bulk", "shear", "g_over_b"]

Results are written as they are made (atomically) under ``OUT/<configuration>/``;
running the same command again reuses every ramp whose settings are unchanged.
"""

from __future__ import annotations

import hashlib
import json
import logging
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from multiscale.errors import ConfigError, MultiscaleError, ParameterError
from multiscale.geometry import Ring
from multiscale.io.json import write_json_atomic
from multiscale.io.toml import read_toml
from multiscale.ring.loads import Load, Ramp, ShearSetup, bulk_loads, quasi_static, shear_loads
from multiscale.ring.model import FORCE_TOLERANCE_N, Fill, RingModel, Stiffness

__all__ = ["Configuration", "Study", "StudyResult", "run_study", "default_study"]

log = logging.getLogger(__name__)

_TOP = {"title", "figure", "seed", "imperfection_mm", "force_tolerance_n", "ring", "stiffness",
        "configuration", "bulk", "shear", "output"}
_BULK = {"load", "max_pressure_mpa", "steps", "unload", "stability"}
_SHEAR = {"pressures_mpa", "max_force_n", "steps", "unload", "force_window_n", "stability"}


def _check_keys(table: dict, known: set, where: str):
    unknown = sorted(set(table) - known)
    if unknown:
        raise ConfigError(f"{where}: unknown key(s) {', '.join(unknown)}; valid keys are "
                          f"{', '.join(sorted(known))}")


@dataclass(frozen=True)
class Configuration:
    """One fill of a study; ``bulk`` and ``shear`` override the study's settings for it."""

    name: str
    fill: str
    seed: int = 0
    bulk: dict = field(default_factory=dict)
    shear: dict = field(default_factory=dict)


@dataclass(frozen=True)
class Study:
    """A parsed study file (see the module docstring)."""

    title: str
    configurations: tuple
    ring: dict = field(default_factory=dict)
    stiffness: dict = field(default_factory=dict)
    seed: int = 0
    imperfection_mm: float = 1e-3
    force_tolerance_n: float = FORCE_TOLERANCE_N
    bulk: dict = field(default_factory=dict)
    shear: dict = field(default_factory=dict)
    output: dict = field(default_factory=dict)
    source: str = ""

    @classmethod
    def from_dict(cls, data: dict, source: str = "study") -> Study:
        _check_keys(data, _TOP, source)
        _check_keys(data.get("bulk", {}), _BULK, f"{source} [bulk]")
        _check_keys(data.get("shear", {}), _SHEAR, f"{source} [shear]")
        confs = data.get("configuration")
        if not confs:
            raise ConfigError(f"{source}: needs at least one [[configuration]] with name and fill")
        parsed = []
        for i, c in enumerate(confs):
            where = f"{source} configuration {i}"
            _check_keys(c, {"name", "fill", "seed", "bulk", "shear"}, where)
            _check_keys(c.get("bulk", {}), _BULK, f"{where} bulk")
            _check_keys(c.get("shear", {}), _SHEAR, f"{where} shear")
            if "name" not in c or "fill" not in c:
                raise ConfigError(f"{where}: needs name and fill")
            parsed.append(Configuration(str(c["name"]), str(c["fill"]), int(c.get("seed", 0)),
                                        dict(c.get("bulk", {})), dict(c.get("shear", {}))))
        return cls(title=str(data.get("title", source)), configurations=tuple(parsed),
                   ring=dict(data.get("ring", {})), stiffness=dict(data.get("stiffness", {})),
                   seed=int(data.get("seed", 0)),
                   imperfection_mm=float(data.get("imperfection_mm", 1e-3)),
                   force_tolerance_n=float(data.get("force_tolerance_n", FORCE_TOLERANCE_N)),
                   bulk=dict(data.get("bulk", {})), shear=dict(data.get("shear", {})),
                   output=dict(data.get("output", {})), source=source)

    @classmethod
    def from_toml(cls, path) -> Study:
        return cls.from_dict(read_toml(path), source=str(path))

    def make_ring(self) -> Ring:
        try:
            return Ring.from_mapping(self.ring)
        except MultiscaleError as exc:
            raise ConfigError(f"{self.source} [ring]: {exc}") from None

    def make_stiffness(self) -> Stiffness:
        values = dict(self.stiffness)
        path = values.pop("calibration", None)
        try:
            if path:
                return Stiffness.from_file(path, **values)
            return Stiffness.default(**values)
        except TypeError as exc:
            raise ConfigError(f"{self.source} [stiffness]: {exc}") from None

    def bulk_settings(self, conf: Configuration | None = None) -> dict:
        """The bulk ramp's settings (defaults, the study's, then ``conf``'s overrides)."""
        b = {"load": "cord", "max_pressure_mpa": 0.07, "steps": 50, "unload": True,
             "stability": True} | self.bulk | (conf.bulk if conf else {})
        if b["load"] not in ("cord", "pressure"):
            raise ConfigError(f"{self.source} [bulk] load must be 'cord' or 'pressure', "
                              f"got {b['load']!r}")
        return b

    def shear_settings(self, conf: Configuration | None = None) -> dict:
        """The shear ramps' settings (defaults, the study's, then ``conf``'s overrides)."""
        return {"pressures_mpa": [0.005, 0.01, 0.02, 0.04, 0.06], "max_force_n": 12.0,
                "steps": 12, "unload": True, "force_window_n": [2.0, 10.0],
                "stability": True} | self.shear | (conf.shear if conf else {})


def _key(*parts) -> str:
    return hashlib.sha256(json.dumps(parts, sort_keys=True, default=str).encode()).hexdigest()[:16]


def _slug(name: str) -> str:
    return "".join(ch if ch.isalnum() else "_" for ch in name).strip("_").lower()


# ------------------------------------------------------------------ running
@dataclass(frozen=True, eq=False)
class ConfigurationResult:
    """The ramps and the measured table of one configuration."""

    name: str
    model: RingModel
    bulk: Ramp
    shears: tuple
    rows: tuple
    directory: Path


@dataclass(frozen=True, eq=False)
class StudyResult:
    study: Study
    configurations: tuple
    out: Path
    seconds: float
    files: tuple

    def table(self) -> dict:
        """``{"configurations": {name: [row, ...]}}`` (the ``--json`` form)."""
        return {"configurations": {c.name: [dict(r) for r in c.rows] for c in self.configurations}}


def _perturbed(model: RingModel, x, amplitude: float, entropy: list) -> np.ndarray:
    """``x`` with the wall nodes displaced by N(0, amplitude) (mm), seeded by ``entropy``.

    Breaks the ring's symmetry so that FIRE can leave an unstable symmetric
    equilibrium; the entropy (``[seed, 1]`` for the bulk ramp, ``[seed, 2, k]`` for
    the shear ramp at the k-th pressure) is recorded in ``table.json``.
    """
    x = np.array(x, dtype=float)
    rng = np.random.default_rng(np.random.SeedSequence(entropy))
    x[: model.n_nodes] += rng.normal(scale=amplitude, size=(model.n_nodes, 2))
    return x


def _imperfect_start(model: RingModel, amplitude: float, seed: int) -> np.ndarray:
    return _perturbed(model, model.initial_state(), amplitude, [seed, 1])


def _cached_ramp(path: Path, key: str):
    if path.exists():
        try:
            data = json.loads(path.read_text(encoding="utf-8"))
            if data.get("study_key") == key:
                return Ramp.from_dict(data)
        except (OSError, json.JSONDecodeError, ConfigError):
            return None
    return None


def _save_ramp(path: Path, ramp: Ramp, key: str):
    data = ramp.to_dict()
    data["study_key"] = key
    write_json_atomic(path, data)


def run_configuration(study: Study, conf: Configuration, out: Path, progress: bool = False,
                      ring: Ring | None = None, stiffness: Stiffness | None = None):
    """Run the bulk ramp and the shear ramps of one configuration (reusing saved ramps)."""
    from multiscale.studies.analysis import analyse_configuration

    ring = ring or study.make_ring()
    stiffness = stiffness or study.make_stiffness()
    seed = study.seed * 1000 + conf.seed
    model = RingModel.build(ring, Fill.parse(conf.fill, seed=seed), stiffness)
    directory = out / _slug(conf.name)
    bulk = study.bulk_settings(conf)
    tol = study.force_tolerance_n
    base_key = [ring.parameters(), stiffness.to_dict(), model.fill.to_dict(),
                study.imperfection_mm, seed, tol]
    bkey = _key(base_key, bulk)
    bulk_path = directory / "bulk.json"
    ramp = _cached_ramp(bulk_path, bkey)
    x0 = _imperfect_start(model, study.imperfection_mm, seed)
    if ramp is None:
        p_max = float(bulk["max_pressure_mpa"])
        if bulk["load"] == "cord":
            loads = bulk_loads(p_max * ring.outer_radius * ring.height, int(bulk["steps"]),
                               bool(bulk["unload"]), kind="cord")
        else:
            loads = bulk_loads(p_max, int(bulk["steps"]), bool(bulk["unload"]))
        ramp = quasi_static(model, loads, x0, kind="bulk", force_tolerance_n=tol,
                            progress=progress, label=conf.name,
                            stability=bool(bulk["stability"]))
        _save_ramp(bulk_path, ramp, bkey)
    shear = study.shear_settings(conf)
    shears = []
    seeds = {"bulk": [seed, 1], "shear": []}
    for k, p in enumerate(shear["pressures_mpa"]):
        entropy = [seed, 2, k]
        seeds["shear"].append(entropy)
        skey = _key(base_key, bulk, shear, p, entropy)
        path = directory / f"shear_{p:g}.json"
        s_ramp = _cached_ramp(path, skey)
        if s_ramp is None:
            start = _pressurised_state(model, ramp, float(p), tol, conf.name,
                                       study.imperfection_mm, entropy)
            setup = ShearSetup.at(model, start)
            loads = shear_loads(float(p), float(shear["max_force_n"]), int(shear["steps"]),
                                bool(shear["unload"]))
            s_ramp = quasi_static(model, loads, start, shear=setup, kind="shear",
                                  force_tolerance_n=tol, progress=progress,
                                  label=f"{conf.name} P={p:g}",
                                  stability=bool(shear["stability"]))
            _save_ramp(path, s_ramp, skey)
        shears.append(s_ramp)
    rows = analyse_configuration(study, model, ramp, shears, conf)
    write_json_atomic(directory / "table.json", {"name": conf.name, "rows": list(rows),
                                                 "model": model.describe(), "seed": seed,
                                                 "perturbation_mm": study.imperfection_mm,
                                                 "perturbation_entropy": seeds})
    return ConfigurationResult(conf.name, model, ramp, tuple(shears), rows, directory)


def _pressurised_state(model: RingModel, bulk: Ramp, pressure: float, tol: float, label: str,
                       amplitude: float = 0.0, entropy=(0,)):
    """The state at ``pressure`` on the loading branch of the bulk ramp, perturbed
    (:func:`_perturbed`) and relaxed at exactly P."""
    p = bulk.column("pressure_equivalent_mpa")
    top = int(np.argmax(p))
    branch = p[: top + 1]
    i = int(np.argmin(np.abs(branch - pressure)))
    start = _perturbed(model, bulk.states[i], amplitude, list(entropy))
    res = model.relax(start, _pressure_load(model, pressure), tol,
                      where=f"{label}: pressure {pressure:g} MPa before shear")
    return res.x


def _pressure_load(model, pressure):
    from multiscale.ring.loads import kernel_load

    return kernel_load(model, Load(pressure_mpa=pressure))


def run_study(study: Study, out, progress: bool = False) -> StudyResult:
    """Run every configuration of ``study`` and write CSV, figures, VTU and ``summary.md``."""
    from multiscale.studies.analysis import write_outputs

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    ring, stiffness = study.make_ring(), study.make_stiffness()
    results = []
    for conf in study.configurations:
        log.info("study %s: configuration %s", study.title, conf.name)
        results.append(run_configuration(study, conf, out, progress, ring, stiffness))
    seconds = time.perf_counter() - t0
    partial = StudyResult(study, tuple(results), out, seconds, ())
    files = write_outputs(partial)
    return StudyResult(study, tuple(results), out, seconds, tuple(files))


def default_study(fill: str = "studies/packings/N7/packings.json:0", quick: bool = False) -> Study:
    """The main job: the 7-particle ring, a 50-step cord ramp and shear at 5 pressures.

    ``quick``: 10 bulk steps and shear at 2 pressures with 5 steps (for tests).
    """
    data = {
        "title": "7 particles per cell: bulk and shear (the main job)",
        "configuration": [{"name": "7 particles", "fill": fill}],
        "bulk": {"load": "cord", "max_pressure_mpa": 0.07, "steps": 50, "unload": True},
        "shear": {"pressures_mpa": [0.01, 0.02, 0.03, 0.045, 0.06], "max_force_n": 12.0,
                  "steps": 12, "unload": True},
        "output": {"figures": ["bulk", "shear", "g_over_b"]},
    }
    if quick:
        data["bulk"] |= {"steps": 10}
        data["shear"] |= {"pressures_mpa": [0.03, 0.06], "steps": 6}
    return Study.from_dict(data, source="default study")


def check_positive(name, value):  # small helper for the CLI
    if value is not None and value <= 0:
        raise ParameterError(f"{name} must be > 0, got {value!r}")
    return value
