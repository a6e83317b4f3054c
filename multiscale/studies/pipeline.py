"""A whole study: run (:mod:`.runner`), analyse (:mod:`.analysis`), write (:mod:`.report`).

The modules form one chain, spec -> runner -> analysis -> report, and this module
is its end: each configuration's files are written as soon as its ramps are done,
the figures and ``summary.md`` when all are.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass
from pathlib import Path

from multiscale.studies.analysis import StudyAnalysis, analyse_configuration, analyse_study
from multiscale.studies.report import write_configuration, write_study
from multiscale.studies.runner import ConfigurationRun, run
from multiscale.studies.spec import StudySpec

__all__ = ["StudyResult", "run_study"]

log = logging.getLogger(__name__)


@dataclass(frozen=True, eq=False)
class StudyResult:
    """A finished study: its spec, ramps, analysis and files.

    Attributes
    ----------
    spec : StudySpec
    runs : tuple of ConfigurationRun
    analysis : StudyAnalysis
    out : Path
    seconds : float
        Wall-clock time of this call.
    files : tuple of Path
    """

    spec: StudySpec
    runs: tuple[ConfigurationRun, ...]
    analysis: StudyAnalysis
    out: Path
    seconds: float
    files: tuple[Path, ...]

    @property
    def reused(self) -> int:
        """Ramps read back from an earlier run."""
        return sum(r.reused for r in self.runs)

    def table(self) -> dict:
        """The ``--json`` form: rows per configuration, the verdict and the caveats."""
        return self.analysis.table()


def run_study(spec: StudySpec, out, progress: bool = False) -> StudyResult:
    """Run every configuration of ``spec`` and write its files under ``out``."""
    out = Path(out)
    t0 = time.perf_counter()
    runs, analyses, files = [], [], []
    for conf_run in run(spec, out, progress=progress):
        analysis = analyse_configuration(conf_run)
        files += write_configuration(conf_run, analysis)
        runs.append(conf_run)
        analyses.append(analysis)
    study = analyse_study(analyses)
    seconds = time.perf_counter() - t0
    reused = sum(r.reused for r in runs)
    files += write_study(out, spec.title, seconds, reused, spec.n_ramps(), study,
                         spec.output.figures)
    return StudyResult(spec, tuple(runs), study, out, seconds, tuple(files))
