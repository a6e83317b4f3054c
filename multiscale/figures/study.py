"""The figures of a study (paper Figs. 3, 4, 5 and 6) from its ensembles.

Each function takes the :class:`multiscale.studies.ensemble.EnsembleAnalysis` of
every configuration and writes one PNG. Pressures and moduli are drawn in units of
the particles' E with MPa on the opposite axis; one quantity per axis; loading solid
with filled markers, unloading dashed with open markers; one colour per
configuration (per pressure in the shear panels) throughout. With several
realisations the curves are the ensemble's mean (step by step: every realisation
runs the same loads) with a band or error bars of one standard deviation, and every
realisation drawn thin behind it.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from matplotlib import colormaps
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from multiscale.figures.canvas import label_with_power, mpa_axis, new_figure, save_png
from multiscale.studies.trends import POOR_FIT_R2

if TYPE_CHECKING:
    from multiscale.studies.ensemble import EnsembleAnalysis

__all__ = ["bulk_figure", "g_over_b_figure", "shear_figure", "single_disk_figure"]

_LEGEND = {"fontsize": 7, "framealpha": 0.85}
_WINDOW = "0.92"


def _colours(n: int) -> list:
    cmap = colormaps["tab10"]
    return [cmap(i % 10) for i in range(n)]


def _close_to_the_eye(a, b) -> bool:
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    scale = max(float(np.max(np.abs(a))), float(np.max(np.abs(b))), 1e-300)
    return a.shape == b.shape and float(np.max(np.abs(a - b))) <= 1e-3 * scale


def _mean_std(curves, name: str) -> tuple[np.ndarray, np.ndarray]:
    """Mean and sample standard deviation of array ``name`` of several curves, step by
    step over the steps all of them have (a ramp may end early); NaN std for one curve."""
    n = min(len(getattr(c, name)) for c in curves)
    values = np.array([np.asarray(getattr(c, name), dtype=float)[:n] for c in curves])
    if len(curves) == 1:
        return values[0], np.full(n, np.nan)
    with np.errstate(invalid="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # all-NaN steps (B off the branch)
        return np.nanmean(values, axis=0), np.nanstd(values, axis=0, ddof=1)


class _MeanBulk:
    """The ensemble's mean bulk curve (and standard deviations), step by step."""

    def __init__(self, ensemble):
        curves = [a.bulk for a in ensemble.realisations]
        self.n = len(curves)
        self.pressure_mpa, _ = _mean_std(curves, "pressure_mpa")
        self.tension_n, _ = _mean_std(curves, "tension_n")
        self.area_strain, self.area_strain_std = _mean_std(curves, "area_strain")
        self.bulk_modulus_mpa, self.bulk_modulus_std = _mean_std(curves, "bulk_modulus_mpa")
        self.loading = np.asarray(curves[0].loading)[: len(self.pressure_mpa)]
        self.is_cord = curves[0].is_cord


def _mean_bulk(ensemble) -> _MeanBulk:
    return _MeanBulk(ensemble)


def _same_curves(ensembles) -> dict[int, int]:
    """``{k: j}`` for every configuration k whose (mean) bulk curve cannot be told from
    that of an earlier one j in the figure (differences below 1e-3 of the range), e.g.
    the 44 and 44.5 mm disks, which never touch the walls."""
    same = {}
    means = [_mean_bulk(a) for a in ensembles]
    for k, a in enumerate(means):
        for j in range(k):
            b = means[j]
            if (_close_to_the_eye(b.area_strain, a.area_strain)
                    and _close_to_the_eye(b.pressure_mpa, a.pressure_mpa)):
                same[k] = j
                break
    return same


def _thin(ax, x, y, colour) -> None:
    """One realisation behind the ensemble's mean."""
    ax.plot(x, y, "-", color=colour, lw=0.5, alpha=0.35, zorder=1)


#: Curves with more points than this are drawn without markers (lines only).
_MAX_MARKERS = 30


def _branches(ax, x, y, loading, colour, size=3.5, width=1.0) -> None:
    """Loading solid with filled markers, unloading (from the top) dashed with open ones."""
    top = int(np.flatnonzero(loading)[-1]) if np.any(loading) else len(x) - 1
    marker = "o" if len(x) <= _MAX_MARKERS else None
    ax.plot(x[: top + 1], y[: top + 1], "-", marker=marker, ms=size, color=colour,
            lw=1.2 * width)
    if top + 1 < len(x):
        ax.plot(x[top:], y[top:], "--", marker=marker, ms=size, color=colour,
                lw=1.0 * width, mfc="white")


def _branch_handles(markers: bool = True) -> list:
    marker = "o" if markers else None
    return [Line2D([], [], color="0.3", ls="-", marker=marker, ms=3.5, label="loading"),
            Line2D([], [], color="0.3", ls="--", marker=marker, ms=3.5, mfc="white",
                   label="unloading")]


def _colour_handles(names, colours) -> list:
    return [Line2D([], [], color=c, lw=2.0, label=n) for n, c in zip(names, colours,
                                                                      strict=True)]


def _figure_legend(fig, handles, title=None) -> None:
    fig.legend(handles=handles, loc="outside lower center", ncols=min(len(handles), 6),
               fontsize=8, frameon=False, title=title, title_fontsize=8)


def bulk_figure(ensembles: Sequence[EnsembleAnalysis], path: str | Path) -> Path:
    """Fig. 3: the bulk ramp (cord tension against area strain, with the staircase of
    rearrangements of realisation 0), B against P, and the compression fraction per
    pressure bin; ensemble means with one standard deviation."""
    fig, axes = new_figure(1, 3, (15.5, 5.2))
    ramp_ax, b_ax, frac_ax = axes[0]
    colours = _colours(len(ensembles))
    e = ensembles[0].youngs_modulus_mpa
    means = [_mean_bulk(a) for a in ensembles]
    cord = all(m.is_cord for m in means)
    b_all = []
    markers = all(len(m.pressure_mpa) <= _MAX_MARKERS for m in means)
    same = _same_curves(ensembles)
    covered = set(same.values())
    several = any(m.n > 1 for m in means)
    for k, (a, m, colour) in enumerate(zip(ensembles, means, colours, strict=True)):
        load = m.tension_n if cord else m.pressure_mpa
        if m.n > 1:
            for r in a.realisations:
                _thin(ramp_ax, r.bulk.area_strain, r.bulk.tension_n if cord
                      else r.bulk.pressure_mpa, colour)
            ramp_ax.fill_betweenx(load, m.area_strain - m.area_strain_std,
                                  m.area_strain + m.area_strain_std, color=colour,
                                  alpha=0.15, lw=0)
        width = 2.5 if k in covered else 1.0  # a halo around the identical curve on top
        _branches(ramp_ax, m.area_strain, load, m.loading, colour, size=2.5, width=width)
        first = a.first.bulk
        snap = first.rearranged & first.loading
        first_load = first.tension_n if cord else first.pressure_mpa
        ramp_ax.plot(first.area_strain[snap], first_load[snap], "x", color="k", ms=5,
                     mew=0.9)
        up = m.loading & np.isfinite(m.bulk_modulus_mpa)
        x, y = m.pressure_mpa[up] / e, m.bulk_modulus_mpa[up] / e
        b_ax.plot(x, y, "-", color=colour, lw=1.2 * width)
        if m.n > 1:
            dy = m.bulk_modulus_std[up] / e
            b_ax.fill_between(x, y - dy, y + dy, color=colour, alpha=0.15, lw=0)
        b_all.append(m.bulk_modulus_mpa[up])
    ramp_ax.set_title("bulk ramp" + (" (ensemble mean ± std)" if several else ""))
    label_with_power(ramp_ax, "x", "area strain of the cavity")
    label_with_power(ramp_ax, "y", "cord tension T (N)" if cord else "pressure P (MPa)")
    b_ax.set_title("bulk modulus (loading branch)")
    label_with_power(b_ax, "x", "P / E")
    b_values = np.concatenate(b_all) if b_all else np.zeros(0)
    if b_values.size and np.all(b_values > 0):  # B spans decades between configurations
        b_ax.set_yscale("log")
        b_ax.set_ylabel("B / E (log scale)")
    else:
        label_with_power(b_ax, "y", "B / E")
    mpa_axis(b_ax, "x", e, "P (MPa)")
    mpa_axis(b_ax, "y", e, "B (MPa)")
    _compression_bars(frac_ax, ensembles, colours, e)
    snaps = Line2D([], [], color="k", ls="", marker="x", ms=5,
                   label="contacts change" + (" (realisation 0)" if several else ""))
    names = [_label(a) + (f" (≈ {ensembles[same[k]].name})" if k in same else "")
             for k, a in enumerate(ensembles)]
    _figure_legend(fig, _colour_handles(names, colours)
                   + _branch_handles(markers) + [snaps])
    return save_png(fig, path)


def _label(ensemble) -> str:
    """The configuration's name, with its realisations when there are several."""
    if ensemble.n_bulk == 1:
        return ensemble.name
    return f"{ensemble.name} ({ensemble.n_bulk} bulk, {ensemble.n_shear} shear)"


def _compression_bars(ax, ensembles, colours, e) -> None:
    """Grouped bars: within each pressure bin one bar per configuration, side by side,
    with one standard deviation of the realisations' fractions."""
    shown = [(a, c) for a, c in zip(ensembles, colours, strict=True)
             if a.compression is not None]
    share = 0.8 / max(len(shown), 1)
    for k, (a, colour) in enumerate(shown):
        edges = a.compression.bin_edges / e
        widths = np.diff(edges)
        left = edges[:-1] + (0.1 + k * share) * widths
        frac = a.compression.fraction
        ok = np.isfinite(frac)
        err = a.compression_std if a.n_bulk > 1 else None
        ax.bar(left[ok], frac[ok], width=share * widths[ok], align="edge", color=colour,
               edgecolor="0.2", lw=0.4)
        if err is not None:
            centre = left + 0.5 * share * widths
            good = ok & np.isfinite(err)
            ax.errorbar(centre[good], frac[good], yerr=err[good], fmt="none", ecolor="0.2",
                        elinewidth=0.8, capsize=2)
        for x0 in edges:
            ax.axvline(x0, color="0.8", lw=0.6, zorder=0)
    ax.set_title("compression share of the strain per P bin")
    ax.set_ylim(0.0, 1.05)
    label_with_power(ax, "x", "P / E")
    ax.set_ylabel(r"$\langle\gamma_C\rangle\,/\,(\langle\gamma_C\rangle"
                  r" + \langle\gamma_R\rangle)$")
    mpa_axis(ax, "x", e, "P (MPa)")


def _pressure_colours(ensembles) -> dict:
    pressures = sorted({r.nominal_pressure_mpa for a in ensembles for r in a.rows})
    cmap = colormaps["plasma"]
    n = max(len(pressures) - 1, 1)
    return {p: cmap(0.8 * i / n) for i, p in enumerate(pressures)}


def _force_panel(ax, a, colours) -> None:
    """F against the shear strain at every pressure of one configuration: the mean of
    its sheared realisations step by step (thin: each realisation)."""
    f_min, f_max = a.first.force_window_n
    ax.axhspan(f_min, f_max, color=_WINDOW, zorder=0)
    for j, row in enumerate(a.rows):
        curves = [r.shears[j] for r in a.sheared if len(r.shears) > j]
        if not curves:
            continue
        colour = colours[row.nominal_pressure_mpa]
        if len(curves) > 1:
            for c in curves:
                _thin(ax, c.strain, c.force_n, colour)
        strain, _ = _mean_std(curves, "strain")
        force, _ = _mean_std(curves, "force_n")
        _branches(ax, strain, force, np.asarray(curves[0].loading)[: len(strain)], colour,
                  size=3)
    ax.axvline(0.0, color="0.6", lw=0.6, zorder=0)
    ax.set_title(_label(a))
    label_with_power(ax, "x", "shear strain of the cavity")
    ax.set_ylabel("tangential force F (N)")


def shear_figure(ensembles: Sequence[EnsembleAnalysis], path: str | Path) -> Path:
    """Fig. 4: force against shear strain per configuration and pressure, and G against P
    (ensemble means, error bars of one standard deviation)."""
    n = len(ensembles)
    ncols = min(4, n + 1)
    nrows = -(-(n + 1) // ncols)
    fig, axes = new_figure(nrows, ncols, (4.4 * ncols, 4.0 * nrows + 0.7))
    flat = axes.ravel()
    for ax in flat[n + 1:]:
        ax.set_axis_off()
    colours = _pressure_colours(ensembles)
    for ax, a in zip(flat, ensembles, strict=False):
        _force_panel(ax, a, colours)
    _modulus_panel(flat[n], ensembles, "G_over_E", "G / E", "shear modulus")
    mpa_axis(flat[n], "y", ensembles[0].youngs_modulus_mpa, "G (MPa)")
    e = ensembles[0].youngs_modulus_mpa
    pressure_handles = [Line2D([], [], color=c, lw=2.0, label=f"P = {p:g} MPa ({p / e:.2g} E)")
                        for p, c in colours.items()]
    _figure_legend(fig, pressure_handles + _branch_handles()
                   + [Patch(color=_WINDOW, label="force window of the G fit")])
    return save_png(fig, path)


def _fit_markers(ax, x, y, r2, colour, label, yerr=None) -> None:
    """Circles where the G fit is good, crosses where its R^2 < POOR_FIT_R2 (or no fit);
    error bars ``yerr`` (one standard deviation) where given."""
    x, y, r2 = (np.asarray(v, dtype=float) for v in (x, y, r2))
    ax.plot(x, y, "-", color=colour, lw=1.0, label=label)
    if yerr is not None:
        yerr = np.asarray(yerr, dtype=float)
        ok = np.isfinite(yerr) & np.isfinite(y)
        if np.any(ok):
            ax.errorbar(x[ok], y[ok], yerr=yerr[ok], fmt="none", ecolor=colour,
                        elinewidth=0.9, capsize=2.5)
    good = np.isfinite(r2) & (r2 >= POOR_FIT_R2)
    ax.plot(x[good], y[good], "o", color=colour, ms=5)
    ax.plot(x[~good], y[~good], "x", color=colour, ms=7, mew=1.5)


def _legend_with_quality(ax, what: str) -> None:
    handles, _ = ax.get_legend_handles_labels()
    quality = [Line2D([], [], color="0.3", ls="", marker="o", ms=5,
                      label=f"{what} R² ≥ {POOR_FIT_R2:g}"),
               Line2D([], [], color="0.3", ls="", marker="x", ms=7, mew=1.5,
                      label=f"{what} R² < {POOR_FIT_R2:g}")]
    ax.legend(handles=handles + quality, loc="best", **_LEGEND)


#: The G panel writes the R^2 beside every point for at most this many configurations.
_MAX_ANNOTATED = 3


def _modulus_panel(ax, ensembles, column: str, label: str, title: str,
                   colours=None) -> None:
    """``column`` (G/E or G/B) against P/E: the ensemble mean with error bars of one
    standard deviation, each sheared realisation's points faint behind it."""
    colours = _colours(len(ensembles)) if colours is None else colours
    e = ensembles[0].youngs_modulus_mpa
    several = any(a.n_shear > 1 for a in ensembles)
    annotate = len(ensembles) <= _MAX_ANNOTATED and not several
    for k, (a, colour) in enumerate(zip(ensembles, colours, strict=True)):
        p = a.column("pressure_over_E")
        y = a.column(column)
        r2 = a.column("G_fit_r2")
        if a.n_shear > 1:
            for r in a.sheared:
                ax.plot([row.pressure_over_E for row in r.rows],
                        [getattr(row, column) for row in r.rows], ".", color=colour, ms=3,
                        alpha=0.35, zorder=1)
        _fit_markers(ax, p, y, r2, colour, _label(a),
                     yerr=a.column(column, "std") if a.n_shear > 1 else None)
        for x, v, q in zip(p, y, r2, strict=True):
            if annotate and np.isfinite(v) and np.isfinite(q):
                ax.annotate(f"{q:.2f}", (x, v), textcoords="offset points",
                            xytext=(5, 6 - 9 * (k % 3)), fontsize=6, color=colour)
    ax.axhline(0.0, color="0.4", lw=0.8, zorder=0)
    note = ("numbers: R² of the fit" if annotate else
            "mean ± std of the realisations" if several else "R² in summary.md")
    ax.set_title(f"{title} ({note})")
    label_with_power(ax, "x", "P / E")
    label_with_power(ax, "y", label)
    mpa_axis(ax, "x", e, "P (MPa)")
    _legend_with_quality(ax, "fit" if column == "G_over_E" else "G fit")


def single_disk_figure(ensembles: Sequence[EnsembleAnalysis], path: str | Path) -> Path:
    """Fig. 5: the configurations of one disk per cell: the bulk ramp, G and G/B
    against P (ensemble means ± one standard deviation)."""
    singles = [a for a in ensembles if a.single_disk_mm is not None]
    if not singles:
        raise ValueError("the single-disk figure needs a configuration of one disk per cell")
    colours = _colours(len(singles))
    fig, axes = new_figure(1, 3, (15.5, 5.2))
    ramp_ax, g_ax, gb_ax = axes[0]
    for a, colour in zip(singles, colours, strict=True):
        m = _mean_bulk(a)
        load = m.tension_n if m.is_cord else m.pressure_mpa
        if m.n > 1:
            for r in a.realisations:
                _thin(ramp_ax, r.bulk.area_strain, r.bulk.tension_n if m.is_cord
                      else r.bulk.pressure_mpa, colour)
        _branches(ramp_ax, m.area_strain, load, m.loading, colour, size=2.5)
    ramp_ax.set_title("bulk ramp, one disk per cell")
    label_with_power(ramp_ax, "x", "area strain of the cavity")
    label_with_power(ramp_ax, "y", "cord tension T (N)" if singles[0].first.bulk.is_cord
                     else "pressure P (MPa)")
    _modulus_panel(g_ax, singles, "G_over_E", "G / E", "shear modulus", colours)
    mpa_axis(g_ax, "y", singles[0].youngs_modulus_mpa, "G (MPa)")
    _modulus_panel(gb_ax, singles, "G_over_B", "G / B", "G / B", colours)
    _figure_legend(fig, _colour_handles([_label(a) for a in singles], colours)
                   + _branch_handles())
    return save_png(fig, path)


def g_over_b_figure(ensembles: Sequence[EnsembleAnalysis], path: str | Path) -> Path:
    """Fig. 6: G/B against P for every configuration (crosses: poor G fits; error bars:
    one standard deviation over the sheared realisations)."""
    fig, axes = new_figure(1, 1, (6.6, 5.0))
    ax = axes[0, 0]
    _modulus_panel(ax, ensembles, "G_over_B", "G / B", "G / B against P")
    return save_png(fig, path)
