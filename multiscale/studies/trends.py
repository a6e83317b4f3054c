"""Trends of the moduli against pressure, and the verdict on the paper's four claims.

One place decides what "G falls with P" means; ``summary.md``, the ``run`` and
``study`` commands and the README's text all print :meth:`Verdict.lines` (and
:meth:`Verdict.table_lines`) of :func:`verdict`, so they cannot disagree.

A configuration is an ensemble of as-built realisations (:func:`ensemble_trends`):
a claim is judged on the ensemble mean (the mean over the realisations of each
modulus at each pressure), and the same test is applied to every realisation on its
own, so the verdict says whether the claim holds in the mean and in how many
realisations (B over the bulk realisations, G and G/B over the sheared ones). With
one realisation the mean is that realisation and the lines are those of before the
ensembles. The paper (Pashine et al. 2023) claims: G falls with P, B mostly
rises, G/B falls for every configuration, and G is nearly constant for the 45 mm
single disk.

A quantity *falls* (or *rises*) only when it falls (rises) from every pressure to
the next; otherwise it is *mixed*, and the straight-line slope says where it leans.
A claim about a modulus also needs the modulus to be positive at every pressure: a
negative "modulus" is a fit through a ring that gives way, not a stiffness.
Spreads are (max - min), and relative to |mean|, never to a signed mean.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

__all__ = [
    "CLAIMS",
    "NEARLY_CONSTANT_SPREAD",
    "POOR_FIT_R2",
    "Claim",
    "ConfigurationTrends",
    "EnsembleTrends",
    "Trend",
    "Verdict",
    "configuration_trends",
    "ensemble_trends",
    "trend",
    "verdict",
]

#: A G fit with a coefficient of determination below this gets a caveat.
POOR_FIT_R2 = 0.9
#: G counts as "nearly constant" when (max - min)/|mean| over the pressures is below this.
NEARLY_CONSTANT_SPREAD = 0.25


@dataclass(frozen=True)
class Trend:
    """How one quantity changes with pressure (its finite values, in order of pressure).

    Attributes
    ----------
    n_points : int
        Finite values.
    direction : {"falls", "rises", "mixed", "flat", "undetermined"}
        ``falls``/``rises``: no step between consecutive pressures goes the other
        way (and one at least goes this way); ``mixed``: steps of both signs;
        ``undetermined``: fewer than two values.
    rising_steps, falling_steps : int
        Steps between consecutive pressures that rise / fall.
    sign_changes : int
        Times the value itself changes sign from one pressure to the next.
    negative : int
        Values below zero.
    slope : float
        Least-squares straight-line slope against the pressure (NaN below 2 points).
    spread : float
        max - min.
    relative_spread : float
        (max - min)/|mean| (NaN below 2 points or for a zero mean).
    """

    n_points: int
    direction: str
    rising_steps: int
    falling_steps: int
    sign_changes: int
    negative: int
    slope: float
    spread: float
    relative_spread: float

    @property
    def monotone(self) -> bool:
        return self.direction in ("falls", "rises", "flat")

    def describe(self) -> str:
        """E.g. ``falls (monotone; slope -0.95)`` or ``mixed (2 of 4 steps fall; ...)``."""
        if self.direction == "undetermined":
            return f"undetermined ({self.n_points} value{'s' if self.n_points != 1 else ''})"
        steps = self.n_points - 1
        parts = (["monotone"] if self.monotone else
                 [f"{self.falling_steps} of {steps} steps fall, {self.rising_steps} rise"])
        if self.sign_changes:
            parts.append(f"{self.sign_changes} sign change{'s' if self.sign_changes > 1 else ''}")
        if self.negative:
            parts.append(f"{self.negative} negative")
        parts.append(f"slope {self.slope:.3g}")
        return f"{self.direction} ({'; '.join(parts)})"


def trend(x, y) -> Trend:
    """The :class:`Trend` of ``y`` against ``x`` (non-finite pairs left out)."""
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    ok = np.isfinite(x) & np.isfinite(y)
    order = np.argsort(x[ok], kind="stable")
    x, y = x[ok][order], y[ok][order]
    n = len(y)
    if n < 2:
        return Trend(n, "undetermined", 0, 0, 0, int(np.sum(y < 0)), math.nan, math.nan,
                     math.nan)
    d = np.diff(y)
    rising, falling = int(np.sum(d > 0)), int(np.sum(d < 0))
    if rising == 0 and falling == 0:
        direction = "flat"
    elif rising == 0:
        direction = "falls"
    elif falling == 0:
        direction = "rises"
    else:
        direction = "mixed"
    signs = np.sign(y[y != 0])
    sign_changes = int(np.sum(signs[1:] != signs[:-1]))
    slope = float(np.polyfit(x, y, 1)[0]) if np.ptp(x) > 0 else math.nan
    spread = float(np.ptp(y))
    mean = abs(float(np.mean(y)))
    relative = spread / mean if mean > 0 else math.nan
    return Trend(n, direction, rising, falling, sign_changes, int(np.sum(y < 0)), slope,
                 spread, relative)


@dataclass(frozen=True)
class ConfigurationTrends:
    """The trends of one configuration against P/E, and its caveats.

    Attributes
    ----------
    name : str
    g, b, g_over_b : Trend
        Of G/E, B/E and G/B against P/E.
    caveats : tuple of str
        One line each: poor G fits (R^2 < :data:`POOR_FIT_R2`), missing fits,
        negative moduli.
    single_disk_mm : float or None
        The disk diameter when the configuration is one disk per cell.
    """

    name: str
    g: Trend
    b: Trend
    g_over_b: Trend
    caveats: tuple[str, ...]
    single_disk_mm: float | None = None


def _at(pressures, mask, values=None, fmt=".2f") -> str:
    where = [f"{p:.3g}" for p in np.asarray(pressures)[mask]]
    if values is None:
        return ", ".join(where)
    return ", ".join(f"{w} ({v:{fmt}})" for w, v in zip(where, np.asarray(values)[mask],
                                                        strict=True))


def configuration_trends(name: str, pressure_over_e, g_over_e, b_over_e, g_over_b,
                         g_fit_r2, single_disk_mm: float | None = None,
                         sheared: bool = True) -> ConfigurationTrends:
    """Trends of G/E, B/E and G/B against P/E (arrays, one value per shear pressure).

    ``sheared`` False: a realisation with a bulk ramp only (its G is NaN by design, not
    a missing fit: no caveat about it).
    """
    p = np.asarray(pressure_over_e, dtype=float)
    g = np.asarray(g_over_e, dtype=float)
    b = np.asarray(b_over_e, dtype=float)
    r2 = np.asarray(g_fit_r2, dtype=float)
    caveats = []
    if sheared and np.any(~np.isfinite(g)):
        caveats.append(f"no G fit at P/E = {_at(p, ~np.isfinite(g))} (too few loading steps "
                       "in the force window)")
    if np.any(g < 0):
        caveats.append(f"G < 0 at P/E = {_at(p, g < 0, g, '.2g')}: the ring gives way in "
                       "the force window; a negative slope is not a modulus")
    if np.any(b <= 0):
        caveats.append(f"B <= 0 at P/E = {_at(p, b <= 0, b, '.2g')}: the ring is unstable "
                       "there")
    poor = np.isfinite(r2) & (r2 < POOR_FIT_R2)
    if np.any(poor):
        caveats.append(f"poor G fit (R^2 < {POOR_FIT_R2:g}) at P/E = {_at(p, poor, r2)}")
    return ConfigurationTrends(name, trend(p, g), trend(p, b), trend(p, g_over_b),
                               tuple(caveats), single_disk_mm)


@dataclass(frozen=True)
class EnsembleTrends:
    """The trends of one configuration's ensemble: of its mean, and of every realisation.

    Attributes
    ----------
    name : str
    mean : ConfigurationTrends
        Of the ensemble mean of each modulus at each pressure.
    bulk_realisations : tuple of ConfigurationTrends
        Of every realisation (all have a bulk ramp): the B claims count these.
    shear_realisations : tuple of ConfigurationTrends
        Of the sheared realisations (the first ones): the G and G/B claims count these.
    single_disk_mm : float or None
    """

    name: str
    mean: ConfigurationTrends
    bulk_realisations: tuple[ConfigurationTrends, ...]
    shear_realisations: tuple[ConfigurationTrends, ...]
    single_disk_mm: float | None = None

    @property
    def caveats(self) -> tuple[str, ...]:
        return self.mean.caveats

    @property
    def ensemble(self) -> bool:
        """Whether there is more than one realisation."""
        return len(self.bulk_realisations) > 1

    @classmethod
    def of_one(cls, trends: ConfigurationTrends) -> EnsembleTrends:
        """A configuration of one realisation: its mean is that realisation."""
        return cls(trends.name, trends, (trends,), (trends,), trends.single_disk_mm)


def ensemble_trends(name: str, realisations: Sequence[ConfigurationTrends],
                    n_shear: int, mean: ConfigurationTrends) -> EnsembleTrends:
    """The :class:`EnsembleTrends` of a configuration: ``realisations`` in order (the
    first ``n_shear`` sheared), ``mean`` the trends of the ensemble mean
    (:func:`configuration_trends` of the mean moduli)."""
    realisations = tuple(realisations)
    return EnsembleTrends(name, mean, realisations, realisations[:n_shear],
                          mean.single_disk_mm)


@dataclass(frozen=True)
class Claim:
    """One of the paper's claims and the configurations that show it.

    ``status``: "shown" (by every configuration it concerns), "partly shown", "not
    shown", or "not tested" (no configuration it concerns). A configuration shows it
    when its ensemble mean does; ``holding`` says per configuration in how many of its
    realisations the claim holds: ``(name, holding, realisations)``.
    """

    statement: str
    rule: str
    shown_by: tuple[str, ...]
    not_shown_by: tuple[tuple[str, str], ...]
    holding: tuple[tuple[str, int, int], ...] = ()

    @property
    def status(self) -> str:
        if not self.shown_by and not self.not_shown_by:
            return "not tested"
        if not self.not_shown_by:
            return "shown"
        return "partly shown" if self.shown_by else "not shown"

    def realisations(self, name: str) -> tuple[int, int]:
        """``(holding, realisations)`` of configuration ``name`` ((0, 0) if not concerned)."""
        for n, k, total in self.holding:
            if n == name:
                return k, total
        return 0, 0

    def _count(self, name: str) -> str:
        k, total = self.realisations(name)
        return f" ({k} of {total} realisations)" if total > 1 else ""

    def line(self) -> str:
        total = len(self.shown_by) + len(self.not_shown_by)
        if not total:
            return f"{self.statement}: not tested (no configuration it concerns)"
        parts = []
        if self.shown_by:
            parts.append("yes: " + ", ".join(f"{n}{self._count(n)}" for n in self.shown_by))
        if self.not_shown_by:
            parts.append("no: " + ", ".join(f"{n} [{why}]{self._count(n)}"
                                            for n, why in self.not_shown_by))
        mean = " (in the ensemble mean)" if any(t > 1 for _, _, t in self.holding) else ""
        return (f"{self.statement} ({self.rule}): {self.status}{mean}, {len(self.shown_by)} "
                f"of {total} configuration{'s' if total > 1 else ''} ({'; '.join(parts)})")


@dataclass(frozen=True)
class Verdict:
    """The trends of every configuration and the paper's four claims."""

    configurations: tuple[EnsembleTrends, ...]
    claims: tuple[Claim, ...]

    @property
    def caveats(self) -> tuple[str, ...]:
        """``caveat: NAME: ...`` lines, for every configuration with caveats."""
        return tuple(f"caveat: {c.name}: {text}" for c in self.configurations
                     for text in c.caveats)

    def lines(self) -> list[str]:
        """The verdict as text: one line per claim, then the caveats."""
        return [claim.line() for claim in self.claims] + list(self.caveats)

    def table_lines(self) -> list[str]:
        """A markdown table, configuration by claim: ``yes``/``no`` in the ensemble mean
        and ``k/n`` realisations where it holds (``-``: the claim does not concern it)."""
        lines = ["| configuration | " + " | ".join(c.statement for c in self.claims) + " |",
                 "|---|" + "---|" * len(self.claims)]
        for conf in self.configurations:
            cells = []
            for claim in self.claims:
                k, total = claim.realisations(conf.name)
                if not total:
                    cells.append("-")
                    continue
                mean = "yes" if conf.name in claim.shown_by else "no"
                cells.append(f"{mean} ({k}/{total})")
            lines.append(f"| {conf.name} | " + " | ".join(cells) + " |")
        return lines


def _falls(t: Trend, label: str) -> tuple[bool, str]:
    ok = t.direction == "falls" and t.negative == 0
    return ok, f"{label} {t.describe()}"


def _mostly_rises(t: Trend) -> tuple[bool, str]:
    steps = t.n_points - 1
    ok = steps > 0 and t.rising_steps > steps / 2
    return ok, f"{t.rising_steps} of {max(steps, 0)} steps rise"


def _nearly_constant(t: Trend) -> tuple[bool, str]:
    ok = (t.n_points >= 2 and t.negative == 0
          and t.relative_spread < NEARLY_CONSTANT_SPREAD)
    why = f"(max - min)/|mean| {t.relative_spread:.2f}"
    if t.negative:
        why += f", {t.negative} negative"
    return ok, why


@dataclass(frozen=True)
class _ClaimRule:
    statement: str
    rule: str
    realisations: str  # "bulk" or "shear": the realisations it is counted over
    test: object  # ConfigurationTrends -> (bool, why)
    concerns: object = None  # EnsembleTrends -> bool (default: every configuration)


#: The paper's four claims, in the order printed.
CLAIMS = (
    _ClaimRule("G falls with P", "G falls from each pressure to the next and stays > 0",
               "shear", lambda c: _falls(c.g, "G")),
    _ClaimRule("B mostly rises with P", "more than half the steps between pressures rise",
               "bulk", lambda c: _mostly_rises(c.b)),
    _ClaimRule("G/B falls with P for every configuration",
               "G/B falls from each pressure to the next and stays > 0",
               "shear", lambda c: _falls(c.g_over_b, "G/B")),
    _ClaimRule("G nearly constant for the 45 mm single disk",
               f"G > 0 and (max - min)/|mean| < {NEARLY_CONSTANT_SPREAD:g}",
               "shear", lambda c: _nearly_constant(c.g),
               lambda c: c.single_disk_mm == 45.0),
)


def _claim(rule: _ClaimRule, confs: Sequence[EnsembleTrends]) -> Claim:
    yes, no, holding = [], [], []
    for c in confs:
        if rule.concerns is not None and not rule.concerns(c):
            continue
        ok, why = rule.test(c.mean)
        (yes.append(c.name) if ok else no.append((c.name, why)))
        members = c.bulk_realisations if rule.realisations == "bulk" else c.shear_realisations
        holding.append((c.name, sum(bool(rule.test(r)[0]) for r in members), len(members)))
    return Claim(rule.statement, rule.rule, tuple(yes), tuple(no), tuple(holding))


def verdict(configurations: Sequence[EnsembleTrends | ConfigurationTrends]) -> Verdict:
    """The paper's four claims tested on ``configurations``: each in its ensemble mean and
    in every realisation (a :class:`ConfigurationTrends` is an ensemble of one)."""
    confs = tuple(c if isinstance(c, EnsembleTrends) else EnsembleTrends.of_one(c)
                  for c in configurations)
    return Verdict(confs, tuple(_claim(rule, confs) for rule in CLAIMS))
