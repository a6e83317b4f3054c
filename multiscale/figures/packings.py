"""A gallery of packings with their contact lines and phi, like the paper's Fig. 2."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
from matplotlib.lines import Line2D
from matplotlib.patches import Circle, Patch, Polygon

from multiscale.dem.packing import Packing
from multiscale.figures.canvas import new_figure, save_png
from multiscale.geometry import Cell

__all__ = ["draw_packing", "gallery"]

_DISK = "#7fb3d5"
_RATTLER = "0.85"
_CONTACT = "#c0392b"
_HIGHLIGHT = "#fff3b0"


def _upright(packing: Packing) -> Packing:
    """A ring cell turned so that the ring's centre is below it (outer wall on top)."""
    cell = Cell.from_vertices(packing.cell_vertices_mm)
    centroid = cell.centerline.centroid
    if cell.centerline.contains(np.zeros((1, 2)))[0]:
        return packing  # the origin is inside: not a ring cell, draw as given
    t = np.pi / 2 - np.arctan2(centroid[1], centroid[0])
    rot = np.array([[np.cos(t), -np.sin(t)], [np.sin(t), np.cos(t)]])
    return replace(packing, positions_mm=packing.positions_mm @ rot.T,
                   cell_vertices_mm=packing.cell_vertices_mm @ rot.T)


def draw_packing(ax, packing: Packing, highlight: bool = False) -> None:
    """Draw one packing: walls (with thickness), disks, contact lines, phi and count.

    A ring cell is drawn upright, its outer wall on top, as in the paper's Fig. 1b.
    """
    packing = _upright(packing)
    cell = Cell.from_vertices(packing.cell_vertices_mm, packing.wall_thickness_mm)
    outline = cell.centerline.vertices
    width = max(packing.wall_thickness_mm, 0.3)
    ax.add_patch(Polygon(outline, closed=True, fill=False, lw=width * 2.0, ec="0.25",
                         joinstyle="round"))
    if highlight:
        ax.add_patch(Polygon(outline, closed=True, fc=_HIGHLIGHT, ec="none", zorder=-1))
    rattlers = set(packing.rattlers.tolist())
    for i, (x, r) in enumerate(zip(packing.positions_mm, packing.radii_mm, strict=True)):
        ax.add_patch(Circle(x, r, fc=_RATTLER if i in rattlers else _DISK, ec="0.2", lw=0.6))
    for j, k in packing.pp_contacts:
        xj, xk = packing.positions_mm[j], packing.positions_mm[k]
        ax.plot(*np.array([xj, xk]).T, color=_CONTACT, lw=1.0)
    vertices = cell.centerline.vertices
    for j, edge in packing.pw_contacts:
        a, b = vertices[edge], vertices[(edge + 1) % len(vertices)]
        x = packing.positions_mm[j]
        t = np.clip(np.dot(x - a, b - a) / np.dot(b - a, b - a), 0.0, 1.0)
        ax.plot(*np.array([x, a + t * (b - a)]).T, color=_CONTACT, lw=1.0)
    ax.set_aspect("equal")
    pad = 0.05 * np.ptp(outline, axis=0).max()
    ax.set_xlim(outline[:, 0].min() - pad, outline[:, 0].max() + pad)
    ax.set_ylim(outline[:, 1].min() - pad, outline[:, 1].max() + pad)
    ax.set_axis_off()
    d = 2.0 * packing.radii_mm.mean()
    found = "once" if packing.count == 1 else f"{packing.count} times"
    ax.set_title(f"phi = {packing.phi:.4f}, d = {d:.2f} mm\nfound {found}", fontsize=8)


def _legend(fig, highlight: bool) -> None:
    handles = [Patch(fc=_DISK, ec="0.2", label="disk of the force network"),
               Patch(fc=_RATTLER, ec="0.2", label="rattler (held by fewer than 3 contacts)"),
               Line2D([], [], color=_CONTACT, label="contact")]
    if highlight:
        handles.append(Patch(fc=_HIGHLIGHT, ec="0.25", label="densest packing"))
    fig.legend(handles=handles, loc="outside lower center", ncols=len(handles), fontsize=8,
               frameon=False)


def gallery(packings: list[Packing], path: str | Path, title: str = "",
            max_panels: int = 48) -> Path:
    """Draw the packings (densest first, the densest highlighted) into a PNG.

    At most ``max_panels`` are drawn; the title then says how many more there are.
    """
    shown = packings[:max_panels]
    cols = min(6, max(1, len(shown)))
    rows = max(1, math.ceil(len(shown) / cols))
    fig, axes = new_figure(rows, cols, (2.3 * cols, 3.0 * rows + 0.6))
    for ax in axes.ravel():
        ax.set_axis_off()
    for i, (ax, p) in enumerate(zip(axes.ravel(), shown, strict=False)):
        draw_packing(ax, p, highlight=(i == 0))
    hidden = len(packings) - len(shown)
    if hidden:
        more = f"the {len(shown)} densest shown, {hidden} more not drawn"
        title = f"{title} ({more})" if title else more
    if title:
        fig.suptitle(title)
    _legend(fig, highlight=bool(shown))
    return save_png(fig, path, dpi=130)
