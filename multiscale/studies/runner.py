"""Running a study: the ramps of every configuration, saved as they come, reused when unchanged.

For each configuration of a :class:`~multiscale.studies.spec.StudySpec` the runner
builds the ring model as built (its seeded imperfection, :meth:`StudySpec.as_built`),
runs the bulk ramp from its stress-free state, and one displacement-controlled shear
ramp per pressure from the bulk ramp's state nearest that pressure on the loading
branch, under that state's own load (the cord's tension: one load path,
:func:`multiscale.ring.ramp.shear_by_displacement`). Every ramp is written to
``OUT/<configuration>/bulk.json`` or ``shear_<P>.json`` (atomically) as soon as it
is done, with a key of everything it depends on; a later run with the same settings
reads it back instead of computing it again.

All models are built before the first ramp, so a fill that cannot be built (a
missing packing file, a disk too large for the cell) fails before any work.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import logging
from collections.abc import Iterator
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from multiscale.errors import MultiscaleError
from multiscale.io.json import write_json_atomic
from multiscale.ring import Fill, Ramp, RingModel, quasi_static
from multiscale.ring.ramp import shear_by_displacement
from multiscale.studies.spec import ConfigurationSpec, StudySpec

__all__ = ["ConfigurationRun", "build_models", "rough_duration_s", "run", "run_configuration"]

log = logging.getLogger(__name__)

#: Version of the ramps' recipe, part of every ramp's key: a ramp of an older recipe is
#: computed again (2: walls as beams, the ring as built, displacement-driven shear).
RAMP_VERSION = 2

#: Wall-clock seconds per load step, (fast, slow): 0.25 s for a single disk per cell
#: on an idle core, 3 s for 7 or 25 disks per cell on the 2-core machine under load
#: (README "Studies": 226 steps of the main job in 2 to 12 minutes).
SECONDS_PER_STEP = (0.25, 3.0)


@dataclass(frozen=True, eq=False)
class ConfigurationRun:
    """The ramps of one configuration.

    Attributes
    ----------
    spec : ConfigurationSpec
    model : RingModel
    seed : int
        The seed of its imperfections and random fill (:meth:`StudySpec.seed_of`).
    bulk : Ramp
    shears : tuple of Ramp
        One per shear pressure, in the spec's order.
    directory : Path
        Where its files are written.
    reused : int
        Ramps read back from an earlier run.
    as_built : dict
        How the ring was built (:meth:`AsBuilt.to_dict`): beams, imperfection and its
        seed, clearance, wall contact.
    """

    spec: ConfigurationSpec
    model: RingModel
    seed: int
    bulk: Ramp
    shears: tuple[Ramp, ...]
    directory: Path
    reused: int
    as_built: dict

    @property
    def name(self) -> str:
        return self.spec.name


def rough_duration_s(spec: StudySpec) -> tuple[float, float]:
    """A rough range of the wall-clock time of ``spec`` if no ramp is reused, seconds."""
    n = spec.n_load_steps()
    return n * SECONDS_PER_STEP[0], n * SECONDS_PER_STEP[1]


def build_models(spec: StudySpec) -> tuple[RingModel, ...]:
    """The ring model of every configuration, in the spec's order.

    Fills that are quick to build (packings, single disks) are built first, so that
    a bad one fails before the random fills are jammed.
    """
    fills = [Fill.parse(c.fill, seed=spec.seed_of(c)) for c in spec.configurations]
    order = sorted(range(len(fills)), key=lambda i: fills[i].kind == "random")
    models: dict[int, RingModel] = {}
    for i in order:
        conf = spec.configurations[i]
        try:
            models[i] = RingModel.build(spec.ring, fills[i], spec.stiffness,
                                        as_built=spec.as_built(conf))
        except MultiscaleError as exc:
            raise type(exc)(f"{spec.source} configuration {conf.name!r} "
                            f"(fill = {conf.fill!r}): {exc}") from None
    return tuple(models[i] for i in range(len(fills)))


def _key(*parts) -> str:
    return hashlib.sha256(json.dumps(parts, sort_keys=True, default=str).encode()).hexdigest()[:16]


def _cached_ramp(path: Path, key: str) -> Ramp | None:
    if not path.exists():
        return None
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
        if data.get("study_key") == key:
            return Ramp.from_dict(data)
    except (OSError, ValueError, KeyError, TypeError, MultiscaleError):
        log.warning("%s cannot be read back; computing the ramp again", path)
    return None


def _save_ramp(path: Path, ramp: Ramp, key: str) -> None:
    data = ramp.to_dict()
    data["study_key"] = key
    write_json_atomic(path, data)


def bulk_state_at(bulk: Ramp, pressure: float) -> int:
    """The step of ``bulk``'s loading branch whose pressure is nearest ``pressure``."""
    p = bulk.column("pressure_equivalent_mpa")
    top = int(np.argmax(p))
    return int(np.argmin(np.abs(p[: top + 1] - pressure)))


def run_configuration(spec: StudySpec, conf: ConfigurationSpec, model: RingModel, out: Path,
                      progress: bool = False, on_ramp=None) -> ConfigurationRun:
    """Run (or read back) the bulk ramp and the shear ramps of ``conf``.

    ``on_ramp(n_steps: int)`` is called after every ramp with its number of load steps
    (those of :meth:`StudySpec.n_load_steps`), for a progress bar.
    """
    seed = spec.seed_of(conf)
    directory = Path(out) / conf.directory
    tol = spec.force_tolerance_n
    stiffness = {k: v for k, v in model.stiffness.to_dict().items() if k != "source"}
    base = [spec.ring.parameters(), stiffness, model.fill.to_dict(),
            model.as_built.to_dict(), seed, tol, RAMP_VERSION]
    bulk_settings = dataclasses.asdict(conf.bulk)
    shear_settings = dataclasses.asdict(conf.shear)
    reused = 0

    def done(was_reused: bool, n_steps: int) -> None:
        nonlocal reused
        reused += was_reused
        if on_ramp is not None:
            on_ramp(n_steps)

    bulk_key = _key(base, bulk_settings)
    bulk = _cached_ramp(directory / "bulk.json", bulk_key)
    bulk_reused = bulk is not None
    if bulk is None:
        log.info("%s: bulk ramp, %d steps", conf.name, conf.bulk.n_states)
        bulk = quasi_static(model, conf.bulk.loads(spec.ring, conf.shear.pressures_mpa),
                            model.initial_state(),
                            kind="bulk",
                            force_tolerance_n=tol, progress=progress, label=conf.name,
                            stability=conf.bulk.stability)
        _save_ramp(directory / "bulk.json", bulk, bulk_key)
    done(bulk_reused, conf.bulk.n_states)
    shears = []
    for p in conf.shear.pressures_mpa:
        key = _key(base, bulk_settings, shear_settings, p)
        path = directory / f"shear_{p:g}.json"
        ramp = _cached_ramp(path, key)
        ramp_reused = ramp is not None
        if ramp is None:
            i = bulk_state_at(bulk, p)
            base_load = replace(bulk.steps[i].load, shear_force_n=0.0)
            log.info("%s: shear ramp from bulk step %d (P = %.4g MPa)", conf.name, i,
                     bulk.steps[i].pressure_equivalent_mpa)
            ramp = shear_by_displacement(
                model, bulk.states[i], base_load, conf.shear.max_force_n, conf.shear.steps,
                unload=conf.shear.unload, force_tolerance_n=tol, progress=progress,
                label=f"{conf.name} P={p:g}", stability=conf.shear.stability)
            _save_ramp(path, ramp, key)
        done(ramp_reused, conf.shear.n_states + 1)
        shears.append(ramp)
    return ConfigurationRun(conf, model, seed, bulk, tuple(shears), directory, reused,
                            model.as_built.to_dict())


def run(spec: StudySpec, out, progress: bool = False) -> Iterator[ConfigurationRun]:
    """Run every configuration of ``spec`` under ``out``, yielding each when it is done.

    With ``progress`` a tqdm bar counts the load steps of the whole study (with its ETA),
    and one bar below it those of the running ramp.
    """
    out = Path(out)
    models = build_models(spec)
    out.mkdir(parents=True, exist_ok=True)
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=spec.n_load_steps(), desc=spec.title[:40], unit="step")
    try:
        for conf, model in zip(spec.configurations, models, strict=True):
            log.info("study %s: configuration %s", spec.title, conf.name)
            if bar is not None:
                bar.set_postfix_str(conf.name)
            yield run_configuration(spec, conf, model, out, progress,
                                    on_ramp=None if bar is None else bar.update)
    finally:
        if bar is not None:
            bar.close()
