"""The figures of a study (paper Figs. 3, 4 and 6) from its analysis.

Each function takes the :class:`multiscale.studies.analysis.ConfigurationAnalysis`
of every configuration and writes one PNG. Pressures and moduli are drawn in
units of the particles' E with MPa on the opposite axis; one quantity per axis;
loading solid with filled markers, unloading dashed with open markers; one colour
per configuration (per pressure in the shear panels) throughout.
"""

from __future__ import annotations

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
    from multiscale.studies.analysis import ConfigurationAnalysis

__all__ = ["bulk_figure", "g_over_b_figure", "shear_figure"]

_LEGEND = {"fontsize": 7, "framealpha": 0.85}
_WINDOW = "0.92"


def _colours(n: int) -> list:
    cmap = colormaps["tab10"]
    return [cmap(i % 10) for i in range(n)]


def _close_to_the_eye(a, b) -> bool:
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    scale = max(float(np.max(np.abs(a))), float(np.max(np.abs(b))), 1e-300)
    return a.shape == b.shape and float(np.max(np.abs(a - b))) <= 1e-3 * scale


def _same_curves(analyses) -> dict[int, int]:
    """``{k: j}`` for every configuration k whose bulk curve cannot be told from that of
    an earlier one j in the figure (differences below 1e-3 of the range), e.g. the 44 and
    44.5 mm disks, which never touch the walls."""
    same = {}
    for k, a in enumerate(analyses):
        for j in range(k):
            b = analyses[j].bulk
            if (_close_to_the_eye(b.area_strain, a.bulk.area_strain)
                    and _close_to_the_eye(b.pressure_mpa, a.bulk.pressure_mpa)):
                same[k] = j
                break
    return same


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


def bulk_figure(analyses: Sequence[ConfigurationAnalysis], path: str | Path) -> Path:
    """Fig. 3: the bulk ramp, B against P, and the compression fraction per pressure bin."""
    fig, axes = new_figure(1, 3, (15.5, 5.2))
    ramp_ax, b_ax, frac_ax = axes[0]
    colours = _colours(len(analyses))
    e = analyses[0].youngs_modulus_mpa
    cord = all(a.bulk.is_cord for a in analyses)
    b_all = []
    markers = all(len(a.bulk.pressure_mpa) <= _MAX_MARKERS for a in analyses)
    same = _same_curves(analyses)
    covered = set(same.values())
    for k, (a, colour) in enumerate(zip(analyses, colours, strict=True)):
        bc = a.bulk
        load = bc.tension_n if cord else bc.pressure_mpa
        width = 2.5 if k in covered else 1.0  # a halo around the identical curve on top
        _branches(ramp_ax, bc.area_strain, load, bc.loading, colour, size=2.5, width=width)
        snap = bc.rearranged & bc.loading
        ramp_ax.plot(bc.area_strain[snap], load[snap], "x", color="k", ms=5, mew=0.9)
        up = bc.loading & np.isfinite(bc.bulk_modulus_mpa)
        b_ax.plot(bc.pressure_mpa[up] / e, bc.bulk_modulus_mpa[up] / e, "-", color=colour,
                  lw=1.2 * width)
        b_all.append(bc.bulk_modulus_mpa[up])
    ramp_ax.set_title("bulk ramp")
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
    _compression_bars(frac_ax, analyses, colours, e)
    snaps = Line2D([], [], color="k", ls="", marker="x", ms=5, label="contacts change")
    names = [a.name + (f" (≈ {analyses[same[k]].name})" if k in same else "")
             for k, a in enumerate(analyses)]
    _figure_legend(fig, _colour_handles(names, colours)
                   + _branch_handles(markers) + [snaps])
    return save_png(fig, path)


def _compression_bars(ax, analyses, colours, e) -> None:
    """Grouped bars: within each pressure bin one bar per configuration, side by side."""
    shown = [(a, c) for a, c in zip(analyses, colours, strict=True) if a.compression is not None]
    share = 0.8 / max(len(shown), 1)
    for k, (a, colour) in enumerate(shown):
        edges = a.compression.bin_edges / e
        widths = np.diff(edges)
        left = edges[:-1] + (0.1 + k * share) * widths
        frac = a.compression.fraction
        ok = np.isfinite(frac)
        ax.bar(left[ok], frac[ok], width=share * widths[ok], align="edge", color=colour,
               edgecolor="0.2", lw=0.4)
        for x0 in edges:
            ax.axvline(x0, color="0.8", lw=0.6, zorder=0)
    ax.set_title("compression share of the strain per P bin")
    ax.set_ylim(0.0, 1.05)
    label_with_power(ax, "x", "P / E")
    ax.set_ylabel(r"$\langle\gamma_C\rangle\,/\,(\langle\gamma_C\rangle"
                  r" + \langle\gamma_R\rangle)$")
    mpa_axis(ax, "x", e, "P (MPa)")


def _pressure_colours(analyses) -> dict:
    pressures = sorted({sc.pressure_mpa for a in analyses for sc in a.shears})
    cmap = colormaps["plasma"]
    n = max(len(pressures) - 1, 1)
    return {p: cmap(0.8 * i / n) for i, p in enumerate(pressures)}


def shear_figure(analyses: Sequence[ConfigurationAnalysis], path: str | Path) -> Path:
    """Fig. 4: force against shear strain per configuration and pressure, and G against P."""
    n = len(analyses)
    ncols = min(4, n + 1)
    nrows = -(-(n + 1) // ncols)
    fig, axes = new_figure(nrows, ncols, (4.4 * ncols, 4.0 * nrows + 0.7))
    flat = axes.ravel()
    for ax in flat[n + 1:]:
        ax.set_axis_off()
    colours = _pressure_colours(analyses)
    for ax, a in zip(flat, analyses, strict=False):
        f_min, f_max = a.force_window_n
        ax.axhspan(f_min, f_max, color=_WINDOW, zorder=0)
        for sc in a.shears:
            _branches(ax, sc.strain, sc.force_n, sc.loading, colours[sc.pressure_mpa], size=3)
        ax.axvline(0.0, color="0.6", lw=0.6, zorder=0)
        ax.set_title(a.name)
        label_with_power(ax, "x", "shear strain of the cavity")
        ax.set_ylabel("tangential force F (N)")
    _g_panel(flat[n], analyses)
    e = analyses[0].youngs_modulus_mpa
    pressure_handles = [Line2D([], [], color=c, lw=2.0, label=f"P = {p:g} MPa ({p / e:.2g} E)")
                        for p, c in colours.items()]
    _figure_legend(fig, pressure_handles + _branch_handles()
                   + [Patch(color=_WINDOW, label="force window of the G fit")])
    return save_png(fig, path)


def _fit_markers(ax, x, y, r2, colour, label) -> None:
    """Circles where the G fit is good, crosses where its R^2 < POOR_FIT_R2 (or no fit)."""
    x, y, r2 = (np.asarray(v, dtype=float) for v in (x, y, r2))
    ax.plot(x, y, "-", color=colour, lw=1.0, label=label)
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


def _g_panel(ax, analyses) -> None:
    colours = _colours(len(analyses))
    e = analyses[0].youngs_modulus_mpa
    for k, (a, colour) in enumerate(zip(analyses, colours, strict=True)):
        p = [r.pressure_over_E for r in a.rows]
        g = [r.G_over_E for r in a.rows]
        r2 = [r.G_fit_r2 for r in a.rows]
        _fit_markers(ax, p, g, r2, colour, a.name)
        for x, y, q in zip(p, g, r2, strict=True):
            if len(analyses) <= _MAX_ANNOTATED and np.isfinite(y) and np.isfinite(q):
                ax.annotate(f"{q:.2f}", (x, y), textcoords="offset points",
                            xytext=(5, 6 - 9 * (k % 3)), fontsize=6, color=colour)
    ax.axhline(0.0, color="0.4", lw=0.8, zorder=0)
    ax.set_title("shear modulus (numbers: R² of the fit)" if len(analyses) <= _MAX_ANNOTATED
                 else "shear modulus (R² in summary.md)")
    label_with_power(ax, "x", "P / E")
    label_with_power(ax, "y", "G / E")
    mpa_axis(ax, "x", e, "P (MPa)")
    mpa_axis(ax, "y", e, "G (MPa)")
    _legend_with_quality(ax, "fit")


def g_over_b_figure(analyses: Sequence[ConfigurationAnalysis], path: str | Path) -> Path:
    """Fig. 6: G/B against P for every configuration (crosses: poor G fits)."""
    fig, axes = new_figure(1, 1, (6.6, 5.0))
    ax = axes[0, 0]
    e = analyses[0].youngs_modulus_mpa
    for a, colour in zip(analyses, _colours(len(analyses)), strict=True):
        _fit_markers(ax, [r.pressure_over_E for r in a.rows], [r.G_over_B for r in a.rows],
                     [r.G_fit_r2 for r in a.rows], colour, a.name)
    ax.axhline(0.0, color="0.4", lw=0.8, zorder=0)
    ax.set_title("G / B against P")
    label_with_power(ax, "x", "P / E")
    label_with_power(ax, "y", "G / B")
    mpa_axis(ax, "x", e, "P (MPa)")
    _legend_with_quality(ax, "G fit")
    return save_png(fig, path)
