"""Running a study: the ramps of every realisation, saved as they come, reused when unchanged.

A configuration of a :class:`~multiscale.studies.spec.StudySpec` is an ensemble of
as-built realisations (``realisations = { bulk = 10, shear = 5 }``). Realisation ``k``
is the ring model built with its own seed (:meth:`StudySpec.seed_of`: its
imperfection, and its random fill); the runner runs its bulk ramp from its
stress-free state and, for the first ``shear`` realisations, one
displacement-controlled shear ramp per pressure from its own bulk ramp's state
nearest that pressure on the loading branch, under that state's own load (the
cord's tension: one load path, :func:`multiscale.ring.ramp.shear_by_displacement`).
Every ramp is written to ``OUT/<configuration>/r<k>/bulk.json`` or
``shear_<P>.json`` (atomically) as soon as it is done, with a key of everything it
depends on (its seed included) and the realisation and seed recorded; a later run
with the same settings reads it back instead of computing it again (realisation 0
also reads a ramp of the layout before the ensembles, ``OUT/<configuration>/bulk.json``).

One realisation (its bulk ramp and its shear ramps) is one task of
:mod:`multiscale.parallel`: :func:`run_realisation` builds its model from the spec
(:func:`build_model`, the one place the study builds a ring model), so tasks are
small to send and need nothing but the spec.

The model of realisation 0 of every configuration is built before the first ramp
(:func:`build_models`), so a fill that cannot be built (a missing packing file, a disk
too large for the cell) fails before any work.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import logging
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from multiscale.errors import MultiscaleError
from multiscale.io.json import write_json_atomic
from multiscale.ring import Fill, Ramp, RingModel, quasi_static
from multiscale.ring.ramp import MAX_SHEAR_DISPLACEMENT_MM, shear_by_displacement
from multiscale.studies.spec import ConfigurationSpec, StudySpec, realisation_load_steps

__all__ = ["RealisationRun", "build_model", "build_models", "realisation_directory",
           "rough_duration_s", "run_realisation"]

log = logging.getLogger(__name__)

#: Version of the ramps' recipe, part of every ramp's key: a ramp of an older recipe is
#: computed again (2: walls as beams, the ring as built, displacement-driven shear).
RAMP_VERSION = 2

#: Wall-clock seconds per load step, (fast, slow): 0.25 s for a single disk per cell
#: on an idle core, 3 s for 7 or 25 disks per cell on the 2-core machine under load
#: (README "Studies": 226 steps of the main job in 2 to 12 minutes).
SECONDS_PER_STEP = (0.25, 3.0)


@dataclass(frozen=True, eq=False)
class RealisationRun:
    """The ramps of one realisation of a configuration.

    Attributes
    ----------
    spec : ConfigurationSpec
    model : RingModel
    realisation : int
        Its index k in the configuration's ensemble (0, 1, ...).
    seed : int
        The seed of its imperfections and random fill (:meth:`StudySpec.seed_of`).
    bulk : Ramp
    shears : tuple of Ramp
        One per shear pressure, in the spec's order; empty for a realisation that is not
        sheared (k >= ``realisations.shear``).
    directory : Path
        Where its files are written (``OUT/<configuration>/r<k>``).
    reused : int
        Ramps read back from an earlier run.
    as_built : dict
        How the ring was built (:meth:`AsBuilt.to_dict`): beams, imperfection and its
        seed, clearance, wall contact.
    """

    spec: ConfigurationSpec
    model: RingModel
    realisation: int
    seed: int
    bulk: Ramp
    shears: tuple[Ramp, ...]
    directory: Path
    reused: int
    as_built: dict

    @property
    def name(self) -> str:
        return self.spec.name

    @property
    def sheared(self) -> bool:
        return bool(self.shears)


def rough_duration_s(spec: StudySpec) -> tuple[float, float]:
    """A rough range of the wall-clock time of ``spec`` if no ramp is reused, seconds."""
    n = spec.n_load_steps()
    return n * SECONDS_PER_STEP[0], n * SECONDS_PER_STEP[1]


def build_model(spec: StudySpec, conf: ConfigurationSpec, realisation: int = 0) -> RingModel:
    """The ring model of realisation ``realisation`` of ``conf``: the one place a study
    builds a model (its fill and imperfection seeded by :meth:`StudySpec.seed_of`)."""
    seed = spec.seed_of(conf, realisation)
    try:
        return RingModel.build(spec.ring, Fill.parse(conf.fill, seed=seed),
                               spec.stiffness_of(conf),
                               as_built=spec.as_built(conf, realisation),
                               friction=spec.friction)
    except MultiscaleError as exc:
        raise type(exc)(f"{spec.source} configuration {conf.name!r} "
                        f"(fill = {conf.fill!r}): {exc}") from None


def build_models(spec: StudySpec) -> tuple[RingModel, ...]:
    """The model of realisation 0 of every configuration, in the spec's order.

    Fills that are quick to build (packings, single disks) are built first, so that
    a bad one fails before the random fills are jammed.
    """
    confs = spec.configurations
    order = sorted(range(len(confs)), key=lambda i: Fill.parse(confs[i].fill).kind == "random")
    models = {i: build_model(spec, confs[i]) for i in order}
    return tuple(models[i] for i in range(len(confs)))


def realisation_directory(out, conf: ConfigurationSpec, realisation: int) -> Path:
    """``OUT/<configuration>/r<k>``: the files of one realisation."""
    return Path(out) / conf.directory / f"r{realisation}"


def _key(*parts) -> str:
    return hashlib.sha256(json.dumps(parts, sort_keys=True, default=str).encode()).hexdigest()[:16]


def _cached_ramp(paths, key: str) -> Ramp | None:
    """The first of ``paths`` that holds a ramp of ``key``, or None."""
    for path in paths:
        if not path.exists():
            continue
        try:
            data = json.loads(path.read_text(encoding="utf-8"))
            if data.get("study_key") == key:
                return Ramp.from_dict(data)
        except (OSError, ValueError, KeyError, TypeError, MultiscaleError):
            log.warning("%s cannot be read back; computing the ramp again", path)
    return None


def _save_ramp(path: Path, ramp: Ramp, key: str, realisation: int, seed: int) -> None:
    data = ramp.to_dict()
    data["study_key"] = key
    data["realisation"] = realisation
    data["seed"] = seed
    write_json_atomic(path, data)


def bulk_state_at(bulk: Ramp, pressure: float) -> int:
    """The step of ``bulk``'s loading branch whose pressure is nearest ``pressure``."""
    p = bulk.column("pressure_equivalent_mpa")
    top = int(np.argmax(p))
    return int(np.argmin(np.abs(p[: top + 1] - pressure)))


def run_realisation(spec: StudySpec, index: int, realisation: int, out,
                    model: RingModel | None = None, progress: bool = False,
                    on_ramp=None) -> RealisationRun:
    """Run (or read back) the bulk ramp and, if it is sheared, the shear ramps of
    realisation ``realisation`` of configuration ``spec.configurations[index]``.

    A task of :mod:`multiscale.parallel` (module-level, its arguments picklable): the
    model is built here from the spec unless given (``model``, that of realisation 0
    built beforehand). ``on_ramp(n_steps: int)`` is called after every ramp with its
    number of load steps (those of :meth:`StudySpec.n_load_steps`), for a progress bar.
    """
    conf = spec.configurations[index]
    seed = spec.seed_of(conf, realisation)
    if model is None:
        model = build_model(spec, conf, realisation)
    directory = realisation_directory(out, conf, realisation)
    # realisation 0 also reads the layout of before the ensembles (same keys)
    legacy = Path(out) / conf.directory if realisation == 0 else None
    tol = spec.force_tolerance_n
    stiffness = {k: v for k, v in model.stiffness.to_dict().items() if k != "source"}
    base = [spec.ring.parameters(), stiffness, model.fill.to_dict(),
            model.as_built.to_dict(), seed, tol, RAMP_VERSION]
    if model.friction.active:  # (frictionless ramps keep the keys of before)
        base.append(model.friction.to_dict())
    bulk_settings = dataclasses.asdict(conf.bulk)
    shear_settings = dataclasses.asdict(conf.shear)
    if conf.shear.max_displacement_mm == MAX_SHEAR_DISPLACEMENT_MM:
        del shear_settings["max_displacement_mm"]  # (the keys of before it was a setting)
    reused = 0

    def done(was_reused: bool, n_steps: int) -> None:
        nonlocal reused
        reused += was_reused
        if on_ramp is not None:
            on_ramp(n_steps)

    def candidates(name: str) -> list[Path]:
        return [directory / name] + ([legacy / name] if legacy is not None else [])

    label = f"{conf.name} r{realisation}"
    bulk_key = _key(base, bulk_settings)
    bulk = _cached_ramp(candidates("bulk.json"), bulk_key)
    bulk_reused = bulk is not None
    if bulk is None:
        log.info("%s: bulk ramp, %d steps", label, conf.bulk.n_states)
        bulk = quasi_static(model, conf.bulk.loads(spec.ring, conf.shear.pressures_mpa),
                            model.initial_state(),
                            kind="bulk",
                            force_tolerance_n=tol, progress=progress, label=label,
                            stability=conf.bulk.stability)
        _save_ramp(directory / "bulk.json", bulk, bulk_key, realisation, seed)
    done(bulk_reused, conf.bulk.n_states)
    shears = []
    sheared = realisation < conf.realisations.shear
    for p in conf.shear.pressures_mpa if sheared else ():
        key = _key(base, bulk_settings, shear_settings, p)
        name = f"shear_{p:g}.json"
        ramp = _cached_ramp(candidates(name), key)
        ramp_reused = ramp is not None
        if ramp is None:
            i = bulk_state_at(bulk, p)
            base_load = replace(bulk.steps[i].load, shear_force_n=0.0)
            log.info("%s: shear ramp from bulk step %d (P = %.4g MPa)", label, i,
                     bulk.steps[i].pressure_equivalent_mpa)
            ramp = shear_by_displacement(
                model, bulk.states[i], base_load, conf.shear.max_force_n, conf.shear.steps,
                unload=conf.shear.unload, force_tolerance_n=tol, progress=progress,
                label=f"{label} P={p:g}", stability=conf.shear.stability,
                history=bulk.history(i), max_displacement_mm=conf.shear.max_displacement_mm)
            _save_ramp(directory / name, ramp, key, realisation, seed)
        done(ramp_reused, conf.shear.n_states + 1)
        shears.append(ramp)
    return RealisationRun(conf, model, realisation, seed, bulk, tuple(shears), directory,
                          reused, model.as_built.to_dict())


def task_order(spec: StudySpec, rows=None) -> list[tuple[int, int]]:
    """``(configuration index, realisation)`` of every task, the longest first.

    A task's length is its number of load steps times, where given, the rows of its
    configuration's model (``rows``, one per configuration: a step's cost grows with
    them, the 25-particle ring's is several times the 7-particle ring's). The
    longest-first order shortens the wall time on several workers (the last task to
    start is a short one); the results never depend on it, they are put back in the
    spec's order and realisation order by their index.
    """
    confs = spec.configurations
    weight = [1.0] * len(confs) if rows is None else [float(r) for r in rows]
    tasks = [(i, k) for i, c in enumerate(confs) for k in range(c.realisations.bulk)]
    return sorted(tasks, key=lambda t: -realisation_load_steps(confs[t[0]], t[1])
                  * weight[t[0]])
