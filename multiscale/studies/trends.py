"""Trends of the moduli against pressure, and the verdict on the paper's four claims.

One place decides what "G falls with P" means; ``summary.md``, the ``run`` and
``study`` commands and the README's text all print :meth:`Verdict.lines`, so they
cannot disagree. The paper (Pashine et al. 2023) claims: G falls with P, B mostly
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
    "NEARLY_CONSTANT_SPREAD",
    "POOR_FIT_R2",
    "Claim",
    "ConfigurationTrends",
    "Trend",
    "Verdict",
    "configuration_trends",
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
                         g_fit_r2, single_disk_mm: float | None = None) -> ConfigurationTrends:
    """Trends of G/E, B/E and G/B against P/E (arrays, one value per shear pressure)."""
    p = np.asarray(pressure_over_e, dtype=float)
    g = np.asarray(g_over_e, dtype=float)
    b = np.asarray(b_over_e, dtype=float)
    r2 = np.asarray(g_fit_r2, dtype=float)
    caveats = []
    if np.any(~np.isfinite(g)):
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
class Claim:
    """One of the paper's claims and the configurations that show it.

    ``status``: "shown" (by every configuration it concerns), "partly shown", "not
    shown", or "not tested" (no configuration it concerns).
    """

    statement: str
    rule: str
    shown_by: tuple[str, ...]
    not_shown_by: tuple[tuple[str, str], ...]

    @property
    def status(self) -> str:
        if not self.shown_by and not self.not_shown_by:
            return "not tested"
        if not self.not_shown_by:
            return "shown"
        return "partly shown" if self.shown_by else "not shown"

    def line(self) -> str:
        total = len(self.shown_by) + len(self.not_shown_by)
        if not total:
            return f"{self.statement}: not tested (no configuration it concerns)"
        parts = []
        if self.shown_by:
            parts.append(f"yes: {', '.join(self.shown_by)}")
        if self.not_shown_by:
            parts.append("no: " + ", ".join(f"{n} [{why}]" for n, why in self.not_shown_by))
        return (f"{self.statement} ({self.rule}): {self.status}, {len(self.shown_by)} of "
                f"{total} configuration{'s' if total > 1 else ''} ({'; '.join(parts)})")


@dataclass(frozen=True)
class Verdict:
    """The trends of every configuration and the paper's four claims."""

    configurations: tuple[ConfigurationTrends, ...]
    claims: tuple[Claim, ...]

    @property
    def caveats(self) -> tuple[str, ...]:
        """``caveat: NAME: ...`` lines, for every configuration with caveats."""
        return tuple(f"caveat: {c.name}: {text}" for c in self.configurations
                     for text in c.caveats)

    def lines(self) -> list[str]:
        """The verdict as text: one line per claim, then the caveats."""
        return [claim.line() for claim in self.claims] + list(self.caveats)


def _claim(statement, rule, confs, test) -> Claim:
    yes, no = [], []
    for c in confs:
        ok, why = test(c)
        (yes.append(c.name) if ok else no.append((c.name, why)))
    return Claim(statement, rule, tuple(yes), tuple(no))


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


def verdict(configurations: Sequence[ConfigurationTrends]) -> Verdict:
    """The paper's four claims tested on ``configurations``."""
    confs = tuple(configurations)
    claims = (
        _claim("G falls with P", "G falls from each pressure to the next and stays > 0",
               confs, lambda c: _falls(c.g, "G")),
        _claim("B mostly rises with P", "more than half the steps between pressures rise",
               confs, lambda c: _mostly_rises(c.b)),
        _claim("G/B falls with P for every configuration",
               "G/B falls from each pressure to the next and stays > 0",
               confs, lambda c: _falls(c.g_over_b, "G/B")),
        _claim("G nearly constant for the 45 mm single disk",
               f"G > 0 and (max - min)/|mean| < {NEARLY_CONSTANT_SPREAD:g}",
               [c for c in confs if c.single_disk_mm == 45.0],
               lambda c: _nearly_constant(c.g)),
    )
    return Verdict(confs, claims)
