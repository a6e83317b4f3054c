"""A whole study: run (:mod:`.runner`), analyse (:mod:`.analysis`, :mod:`.ensemble`), write
(:mod:`.report`).

The modules form one chain, spec -> runner -> analysis -> ensemble -> report, and this
module is its end. One task per realisation of every configuration (its bulk ramp
and its shear ramps, analysed and written under ``OUT/<configuration>/r<k>/`` in the
worker) goes through an executor of :mod:`multiscale.parallel` (in this process,
local processes or a Dask cluster); the results are put back in realisation order by
their index, so the answer does not depend on the number of workers or on the order
the tasks finish. A configuration's ensemble files are written as soon as its last
realisation is in, the figures and ``summary.md`` when all are.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass
from pathlib import Path

from multiscale.parallel import make_executor
from multiscale.studies.analysis import ConfigurationAnalysis, analyse_configuration
from multiscale.studies.ensemble import StudyAnalysis, analyse_ensemble, analyse_study
from multiscale.studies.report import write_configuration, write_ensemble, write_study
from multiscale.studies.runner import (
    RealisationRun,
    build_models,
    run_realisation,
    task_order,
)
from multiscale.studies.spec import StudySpec, realisation_load_steps

__all__ = ["StudyResult", "run_study"]

log = logging.getLogger(__name__)


@dataclass(frozen=True, eq=False)
class StudyResult:
    """A finished study: its spec, ramps, analysis and files.

    Attributes
    ----------
    spec : StudySpec
    runs : tuple of RealisationRun
        Every realisation, configuration by configuration in the spec's order, each in
        realisation order.
    analysis : StudyAnalysis
    out : Path
    seconds : float
        Wall-clock time of this call.
    files : tuple of Path
    workers : int
        Workers of the executor that ran it.
    """

    spec: StudySpec
    runs: tuple[RealisationRun, ...]
    analysis: StudyAnalysis
    out: Path
    seconds: float
    files: tuple[Path, ...]
    workers: int = 1

    @property
    def reused(self) -> int:
        """Ramps read back from an earlier run."""
        return sum(r.reused for r in self.runs)

    def table(self) -> dict:
        """The ``--json`` form: rows per configuration, the verdict and the caveats."""
        return self.analysis.table()


def realisation_task(spec: StudySpec, index: int, realisation: int, out, model=None,
                     progress: bool = False
                     ) -> tuple[RealisationRun, ConfigurationAnalysis, list[Path]]:
    """One task: run realisation ``realisation`` of configuration ``index``, analyse it and
    write its files (module-level and of picklable arguments, for the executors)."""
    run = run_realisation(spec, index, realisation, out, model=model, progress=progress)
    analysis = analyse_configuration(run)
    return run, analysis, write_configuration(run, analysis)


def run_study(spec: StudySpec, out, progress: bool = False, workers: int | None = 1,
              scheduler: str | None = None) -> StudyResult:
    """Run every realisation of every configuration of ``spec`` and write the files under
    ``out``.

    ``workers``: local worker processes (1: in this process; None: all cores, at most
    one per realisation); ``scheduler``: the address of a Dask scheduler instead.
    """
    out = Path(out)
    t0 = time.perf_counter()
    models = build_models(spec)  # realisation 0 of every configuration: fails before work
    out.mkdir(parents=True, exist_ok=True)
    tasks = task_order(spec, [m.n_rows for m in models])
    if scheduler is None:  # no more local workers than tasks
        import os

        workers = min(os.cpu_count() or 1 if workers is None else workers, len(tasks))
    executor = make_executor(workers, scheduler)
    in_process = executor.engine == "serial"
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=spec.n_load_steps(), desc=spec.title[:40], unit="step")
    confs = spec.configurations
    done: dict[tuple[int, int], tuple] = {}
    ensembles: dict[int, object] = {}
    files: list[Path] = []
    try:
        arguments = ((spec, i, k, out, models[i] if k == 0 else None, progress and in_process)
                     for i, k in tasks)
        for j, result in executor.map_unordered(realisation_task, arguments):
            i, k = tasks[j]
            done[(i, k)] = result
            if bar is not None:
                bar.update(realisation_load_steps(confs[i], k))
                bar.set_postfix_str(f"{confs[i].name} r{k}")
            conf = confs[i]
            n = conf.realisations.bulk
            if all((i, kk) in done for kk in range(n)):
                analyses = [done[(i, kk)][1] for kk in range(n)]
                ensemble = analyse_ensemble(analyses, conf.realisations.shear,
                                            conf.shear.pressures_mpa)
                ensembles[i] = ensemble
                files += write_ensemble(out / conf.directory, ensemble)
                log.info("study %s: configuration %s done (%d realisations)", spec.title,
                         conf.name, n)
    finally:
        if bar is not None:
            bar.close()
        executor.close()
    runs = []
    for i, conf in enumerate(confs):
        for k in range(conf.realisations.bulk):
            run, _, written = done[(i, k)]
            runs.append(run)
            files += written
    study = analyse_study([ensembles[i] for i in range(len(confs))])
    seconds = time.perf_counter() - t0
    reused = sum(r.reused for r in runs)
    files += write_study(out, spec.title, seconds, reused, spec.n_ramps(), study,
                         spec.output.figures)
    return StudyResult(spec, tuple(runs), study, out, seconds, tuple(files),
                       executor.workers)
