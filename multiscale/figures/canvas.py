"""Figures on their own Agg canvas (no pyplot, no backend switch), axes helpers, PNG files."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.ticker import FuncFormatter, ScalarFormatter

__all__ = ["label_with_power", "mpa_axis", "new_figure", "save_png"]


def new_figure(nrows: int, ncols: int, size_in: tuple[float, float],
               **subplot_kw) -> tuple[Figure, np.ndarray]:
    """A figure of ``nrows x ncols`` axes (a 2-D array) with constrained layout."""
    fig = Figure(figsize=size_in, layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(nrows, ncols, squeeze=False, **subplot_kw)
    return fig, axes


def save_png(fig: Figure, path: str | Path, dpi: int = 130) -> Path:
    """Write ``fig`` as a PNG (mode 0644 under the usual umask); returns the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=dpi)
    return path


def _plain(axis) -> None:
    formatter = ScalarFormatter(useOffset=False)
    formatter.set_powerlimits((-4, 5))
    axis.set_major_formatter(formatter)


def label_with_power(ax, which: str, label: str) -> None:
    """Label axis ``which`` ("x" or "y") of ``ax``, its power of ten in the label.

    Call after plotting. Small or large values (1e-5) get ticks in units of that
    power and a label ``"P / E (×10⁻⁵)"`` instead of matplotlib's offset text, which
    collides with titles and secondary axes.
    """
    ax.autoscale_view()
    lo, hi = ax.get_xlim() if which == "x" else ax.get_ylim()
    largest = max(abs(lo), abs(hi))
    axis = ax.xaxis if which == "x" else ax.yaxis
    power = math.floor(math.log10(largest)) if largest > 0 else 0
    if -2 <= power <= 3:
        _plain(axis)
    else:
        scale = 10.0**power
        axis.set_major_formatter(FuncFormatter(lambda v, _: f"{v / scale:g}"))
        label = f"{label} (×10$^{{{power}}}$)"
    axis.set_label_text(label)


def mpa_axis(ax, which: str, youngs_modulus_mpa: float, label: str):
    """A second axis in MPa beside an axis in units of the particles' E.

    On top of ``ax`` for ``which="x"``, on its right for ``"y"``; ``label`` names it
    (``"P (MPa)"``). Returns the secondary axis.
    """
    e = float(youngs_modulus_mpa)
    functions = (lambda v: v * e, lambda v: v / e)
    if which == "x":
        second = ax.secondary_xaxis("top", functions=functions)
        second.set_xlabel(label)
        _plain(second.xaxis)
    else:
        second = ax.secondary_yaxis("right", functions=functions)
        second.set_ylabel(label)
        _plain(second.yaxis)
    return second
