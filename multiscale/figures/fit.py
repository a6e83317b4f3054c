"""The fit's map: densest packing fractions over the joints, one row per branch."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from multiscale.figures.canvas import new_figure, save_png

__all__ = ["fit_map"]


def fit_map(result, path: str | Path) -> Path:
    """Scatter of every evaluation: densest phi per disk count (columns) and branch (rows).

    Colour is the densest phi minus its target (blue below, red above, white on
    target); crosses mark unprintable or unsizeable points, the star the best point.
    """
    branches = result.settings.branches
    counts = result.targets.particles
    fig, axes = new_figure(len(branches), len(counts), (4.2 * len(counts),
                                                        3.4 * len(branches)))
    span = 0.05
    for row, branch in enumerate(branches):
        mine = [e for e in result.history if e.branch == branch]
        good = [e for e in mine if e.feasible]
        bad = [e for e in mine if not e.feasible]
        for col, (n, target) in enumerate(zip(counts, result.targets.densest_phi, strict=True)):
            ax = axes[row, col]
            if good:
                x = np.array([[e.joint_spacing, e.joint_offset] for e in good])
                r = np.array([e.densest[col].best - target for e in good])
                sc = ax.scatter(x[:, 0], x[:, 1], c=r, cmap="coolwarm", vmin=-span, vmax=span,
                                s=28, edgecolors="k", linewidths=0.3)
                fig.colorbar(sc, ax=ax, label=f"phi{n} - {target:g}")
            if bad:
                x = np.array([[e.joint_spacing, e.joint_offset] for e in bad])
                ax.scatter(x[:, 0], x[:, 1], marker="x", c="0.5", s=20)
            if result.best.branch == branch:
                ax.scatter([result.best.joint_spacing], [result.best.joint_offset], marker="*",
                           s=160, c="gold", edgecolors="k", zorder=5)
            ax.set_xlabel("joint spacing (share of the cell's angle)")
            ax.set_ylabel("joint offset (mm)")
            ax.set_title(f"{branch} cells: densest {n}-disk phi", fontsize=9)
    return save_png(fig, path, dpi=110)
