r"""The ensemble of a configuration: its realisations' analyses as mean ± standard deviation.

A configuration is run as an ensemble of as-built realisations
(:class:`~multiscale.studies.spec.RealisationsSpec`); each is analysed on its own
(:func:`multiscale.studies.analysis.analyse_configuration`), and this module puts
them together, in realisation order (never in the order they finished):

- per shear pressure, the mean, sample standard deviation and number of finite
  values of P/E, B/E and the compression fraction over every realisation, and of
  G/E and G/B over the sheared ones (G/B is the mean of each realisation's own
  G/B, not mean G over mean B); a realisation whose G could not be fitted is left
  out of G's statistics and counted in their ``n``;
- the compression fraction per pressure bin on bins shared by the realisations (0
  to the bulk ramp's nominal top): :math:`\langle\gamma_C\rangle/(\langle\gamma_C\rangle +
  \langle\gamma_R\rangle)` with the strains averaged over the realisations (as the paper
  averages its experiments), and the standard deviation of the realisations' own
  fractions;
- the trends of the mean and of every realisation
  (:func:`multiscale.studies.trends.ensemble_trends`), from which the verdict says
  whether each of the paper's claims holds in the mean and in how many realisations.

The standard deviation is the sample one (``ddof = 1``), NaN for fewer than two
values; with one realisation every mean is that realisation's value, bit for bit.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from multiscale.errors import MultiscaleError
from multiscale.measure import CompressionFraction
from multiscale.measure.rearrangements import mean_compression_fraction
from multiscale.studies.analysis import ConfigurationAnalysis, TableRow
from multiscale.studies.trends import (
    EnsembleTrends,
    Verdict,
    configuration_trends,
    ensemble_trends,
    verdict,
)

__all__ = ["EnsembleAnalysis", "EnsembleRow", "Statistic", "StudyAnalysis", "analyse_ensemble",
           "analyse_study", "statistic"]

#: Columns of :class:`~multiscale.studies.analysis.TableRow` averaged over every realisation
#: (the rest over the sheared ones).
BULK_COLUMNS = ("pressure_mpa", "pressure_over_E", "B_mpa", "B_over_E", "disk_wall_contacts",
                "compression_fraction")
#: Columns whose standard deviation and count are written beside their mean.
SPREAD_COLUMNS = ("pressure_over_E", "B_over_E", "G_over_E", "G_over_B", "compression_fraction")


@dataclass(frozen=True)
class Statistic:
    """Mean, sample standard deviation (NaN below 2 values) and count of finite values."""

    mean: float
    std: float
    n: int


def statistic(values) -> Statistic:
    """The :class:`Statistic` of the finite entries of ``values`` (NaN mean if none)."""
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if v.size == 0:
        return Statistic(math.nan, math.nan, 0)
    mean = float(v[0]) if v.size == 1 else float(np.mean(v))
    std = float(np.std(v, ddof=1)) if v.size > 1 else math.nan
    return Statistic(mean, std, int(v.size))


@dataclass(frozen=True, eq=False)
class EnsembleRow:
    """One shear pressure of a configuration's ensemble.

    Attributes
    ----------
    nominal_pressure_mpa : float
        The spec's shear pressure.
    columns : tuple of (str, Statistic)
        Every numeric column of :class:`~multiscale.studies.analysis.TableRow`, over the
        realisations it concerns (see the module docstring).
    realisations_bulk, realisations_shear : int
        Realisations in the ensemble, and sheared.
    """

    nominal_pressure_mpa: float
    columns: tuple[tuple[str, Statistic], ...]
    realisations_bulk: int
    realisations_shear: int

    def __getitem__(self, name: str) -> Statistic:
        for key, value in self.columns:
            if key == name:
                return value
        raise KeyError(name)

    def mean(self, name: str) -> float:
        return self[name].mean

    def to_dict(self) -> dict:
        """The columns of ``table.csv``: each column's mean under its own name (so that one
        realisation gives the table of that realisation), ``NAME_std`` and ``NAME_n`` for
        :data:`SPREAD_COLUMNS`, the nominal pressure and the ensemble's sizes."""
        out = {name: value.mean for name, value in self.columns}
        for name in SPREAD_COLUMNS:
            out[f"{name}_std"] = self[name].std
            out[f"{name}_n"] = self[name].n
        out["nominal_pressure_mpa"] = self.nominal_pressure_mpa
        out["realisations_bulk"] = self.realisations_bulk
        out["realisations_shear"] = self.realisations_shear
        return out


@dataclass(frozen=True, eq=False)
class EnsembleAnalysis:
    """The ensemble of one configuration.

    Attributes
    ----------
    name : str
    youngs_modulus_mpa : float
    realisations : tuple of ConfigurationAnalysis
        In realisation order; the first ``n_shear`` are sheared.
    n_shear : int
    rows : tuple of EnsembleRow
        One per shear pressure.
    compression : CompressionFraction or None
        The ensemble's, on the shared bins (None if no realisation has one).
    compression_std : array or None
        Standard deviation of the realisations' own fractions per bin.
    trends : EnsembleTrends
    """

    name: str
    youngs_modulus_mpa: float
    realisations: tuple[ConfigurationAnalysis, ...]
    n_shear: int
    rows: tuple[EnsembleRow, ...]
    compression: CompressionFraction | None
    compression_std: np.ndarray | None
    trends: EnsembleTrends

    @property
    def seeds(self) -> tuple[int, ...]:
        return tuple(r.seed for r in self.realisations)

    @property
    def n_bulk(self) -> int:
        return len(self.realisations)

    @property
    def sheared(self) -> tuple[ConfigurationAnalysis, ...]:
        return self.realisations[: self.n_shear]

    @property
    def first(self) -> ConfigurationAnalysis:
        """Realisation 0."""
        return self.realisations[0]

    @property
    def estimates(self):
        return self.first.estimates

    @property
    def single_disk_mm(self) -> float | None:
        return self.trends.single_disk_mm

    def column(self, name: str, what: str = "mean") -> np.ndarray:
        """``what`` ("mean", "std" or "n") of column ``name`` per shear pressure."""
        return np.array([getattr(r[name], what) for r in self.rows], dtype=float)


def _numeric_columns() -> tuple[str, ...]:
    from dataclasses import fields

    return tuple(f.name for f in fields(TableRow))


def _ensemble_compression(analyses: Sequence[ConfigurationAnalysis]):
    shared = [a.common_compression for a in analyses if a.common_compression is not None]
    if not shared:
        return None, None
    try:
        mean = mean_compression_fraction(shared)
    except MultiscaleError:
        return None, None
    fractions = np.array([c.fraction for c in shared], dtype=float)
    return mean, np.array([statistic(fractions[:, j]).std for j in range(fractions.shape[1])])


def analyse_ensemble(analyses: Sequence[ConfigurationAnalysis], n_shear: int,
                     pressures_mpa: Sequence[float]) -> EnsembleAnalysis:
    """The ensemble of one configuration from its realisations' analyses (in order, the
    first ``n_shear`` sheared) at the shear pressures ``pressures_mpa``."""
    analyses = tuple(analyses)
    if not analyses or not 1 <= n_shear <= len(analyses):
        raise ValueError(f"an ensemble needs 1 <= n_shear = {n_shear} <= "
                         f"{len(analyses)} realisations")
    sheared = analyses[:n_shear]
    rows = []
    for j, p in enumerate(pressures_mpa):
        columns = []
        for name in _numeric_columns():
            members = analyses if name in BULK_COLUMNS else sheared
            columns.append((name, statistic([getattr(a.rows[j], name) for a in members])))
        rows.append(EnsembleRow(float(p), tuple(columns), len(analyses), n_shear))
    first = analyses[0]
    e = first.youngs_modulus_mpa

    def mean(name):
        return [r.mean(name) for r in rows]

    mean_trends = configuration_trends(first.name, mean("pressure_over_E"), mean("G_over_E"),
                                       mean("B_over_E"), mean("G_over_B"), mean("G_fit_r2"),
                                       single_disk_mm=first.trends.single_disk_mm)
    trends = ensemble_trends(first.name, [a.trends for a in analyses], n_shear, mean_trends)
    compression, spread = _ensemble_compression(analyses)
    return EnsembleAnalysis(first.name, e, analyses, n_shear, tuple(rows), compression,
                            spread, trends)


@dataclass(frozen=True, eq=False)
class StudyAnalysis:
    """The ensembles of every configuration of a study and the verdict on the paper's claims."""

    configurations: tuple[EnsembleAnalysis, ...]
    verdict: Verdict

    def table(self) -> dict:
        """``{"configurations": {name: [row, ...]}, "verdict": [...], "caveats": [...]}``
        (rows: :meth:`EnsembleRow.to_dict`), and the seeds of every realisation."""
        return {"configurations": {c.name: [r.to_dict() for r in c.rows]
                                   for c in self.configurations},
                "realisations": {c.name: {"bulk": c.n_bulk, "shear": c.n_shear,
                                          "seeds": list(c.seeds)}
                                 for c in self.configurations},
                "verdict": [claim.line() for claim in self.verdict.claims],
                "caveats": list(self.verdict.caveats)}


def analyse_study(configurations: Sequence[EnsembleAnalysis]) -> StudyAnalysis:
    """The study's analysis from the ensembles of its configurations."""
    confs = tuple(configurations)
    return StudyAnalysis(confs, verdict([c.trends for c in confs]))
