"""Running a study: the ramps of every configuration, saved as they come, reused when unchanged.

For each configuration of a :class:`~multiscale.studies.spec.StudySpec` the runner
builds the ring model, runs the bulk ramp from a seeded imperfect start, and one
shear ramp per pressure from the bulk ramp's state nearest that pressure (perturbed
again, relaxed at exactly that pressure). Every ramp is written to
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
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from multiscale.errors import MultiscaleError
from multiscale.io.json import write_json_atomic
from multiscale.ring import Fill, Load, Ramp, RingModel, ShearSetup, quasi_static
from multiscale.studies.spec import ConfigurationSpec, StudySpec

__all__ = ["ConfigurationRun", "build_models", "rough_duration_s", "run", "run_configuration"]

log = logging.getLogger(__name__)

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
    perturbation_entropy : dict
        ``{"bulk": [seed, 1], "shear": [[seed, 2, k], ...]}``, the seeds of the
        imperfections (:func:`_perturbed`).
    imperfection_mm : float
    """

    spec: ConfigurationSpec
    model: RingModel
    seed: int
    bulk: Ramp
    shears: tuple[Ramp, ...]
    directory: Path
    reused: int
    perturbation_entropy: dict
    imperfection_mm: float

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
            models[i] = RingModel.build(spec.ring, fills[i], spec.stiffness)
        except MultiscaleError as exc:
            raise type(exc)(f"{spec.source} configuration {conf.name!r} "
                            f"(fill = {conf.fill!r}): {exc}") from None
    return tuple(models[i] for i in range(len(fills)))


def _key(*parts) -> str:
    return hashlib.sha256(json.dumps(parts, sort_keys=True, default=str).encode()).hexdigest()[:16]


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


def _pressurised_state(model: RingModel, bulk: Ramp, pressure: float, tol: float, label: str,
                       amplitude: float, entropy: list) -> np.ndarray:
    """The state at ``pressure`` on the loading branch of the bulk ramp, perturbed
    (:func:`_perturbed`) and relaxed at exactly that pressure (hydrostatic)."""
    p = bulk.column("pressure_equivalent_mpa")
    top = int(np.argmax(p))
    i = int(np.argmin(np.abs(p[: top + 1] - pressure)))
    start = _perturbed(model, bulk.states[i], amplitude, entropy)
    ramp = quasi_static(model, [Load(pressure_mpa=pressure)], start, force_tolerance_n=tol,
                        label=f"{label}: pressure {pressure:g} MPa before shear",
                        stability=False)
    return ramp.states[-1]


def run_configuration(spec: StudySpec, conf: ConfigurationSpec, model: RingModel, out: Path,
                      progress: bool = False, on_ramp=None) -> ConfigurationRun:
    """Run (or read back) the bulk ramp and the shear ramps of ``conf``.

    ``on_ramp(n_steps: int)`` is called after every ramp with its number of load steps
    (those of :meth:`StudySpec.n_load_steps`), for a progress bar.
    """
    seed = spec.seed_of(conf)
    directory = Path(out) / conf.directory
    tol = spec.force_tolerance_n
    base = [spec.ring.parameters(), spec.stiffness.to_dict(), model.fill.to_dict(),
            spec.imperfection_mm, seed, tol]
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
        x0 = _perturbed(model, model.initial_state(), spec.imperfection_mm, [seed, 1])
        bulk = quasi_static(model, conf.bulk.loads(spec.ring), x0, kind="bulk",
                            force_tolerance_n=tol, progress=progress, label=conf.name,
                            stability=conf.bulk.stability)
        _save_ramp(directory / "bulk.json", bulk, bulk_key)
    done(bulk_reused, conf.bulk.n_states)
    shears, entropies = [], []
    for k, p in enumerate(conf.shear.pressures_mpa):
        entropy = [seed, 2, k]
        entropies.append(entropy)
        key = _key(base, bulk_settings, shear_settings, p, entropy)
        path = directory / f"shear_{p:g}.json"
        ramp = _cached_ramp(path, key)
        ramp_reused = ramp is not None
        if ramp is None:
            log.info("%s: shear ramp at %g MPa, %d steps", conf.name, p, conf.shear.n_states)
            start = _pressurised_state(model, bulk, p, tol, conf.name, spec.imperfection_mm,
                                       entropy)
            ramp = quasi_static(model, conf.shear.loads(p), start,
                                shear=ShearSetup.at(model, start), kind="shear",
                                force_tolerance_n=tol, progress=progress,
                                label=f"{conf.name} P={p:g}", stability=conf.shear.stability)
            _save_ramp(path, ramp, key)
        done(ramp_reused, conf.shear.n_states + 1)
        shears.append(ramp)
    return ConfigurationRun(conf, model, seed, bulk, tuple(shears), directory, reused,
                            {"bulk": [seed, 1], "shear": entropies}, spec.imperfection_mm)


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
