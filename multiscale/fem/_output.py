"""Files of the virtual experiments: CSV curves, PNG plots, VTU fields for ParaView."""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np

from multiscale.io.csv import write_csv_rows

__all__ = ["plot_contact", "plot_structure", "write_fields", "plot_calibration",
           "write_experiment"]

log = logging.getLogger(__name__)


def _figure(ncols=2):
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, ncols, figsize=(5.0 * ncols, 4.0), constrained_layout=True)
    return plt, fig, np.atleast_1d(axes)


def plot_contact(curve, path) -> Path:
    """Force against approach, and half-width against force with Hertz's line."""
    plt, fig, (left, right) = _figure()
    left.plot(curve.approach_mm * 1e3, curve.force_n, "o-", label="FEM")
    left.set_xlabel("approach (µm)")
    left.set_ylabel("force (N)")
    left.set_title(curve.setup.case)
    right.plot(curve.force_n, curve.half_width_mm * 1e3, "o", label="FEM (moment)")
    right.plot(curve.force_n, curve.contact_edge_mm * 1e3, "x", label="FEM (last node)")
    right.plot(curve.force_n, curve.hertz_half_width_mm * 1e3, "-", label="Hertz")
    right.set_xlabel("force (N)")
    right.set_ylabel("contact half-width (µm)")
    for ax in (left, right):
        ax.grid(alpha=0.3)
        ax.legend()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return Path(path)


def plot_structure(curve, path) -> Path:
    plt, fig, (ax,) = _figure(1)
    x, y = curve.displacement, curve.load
    ax.plot(x, y, "o-", label="FEM")
    ax.plot(x, curve.stiffness * x, "--", label=f"fit: {curve.stiffness:.4g}")
    ax.set_xlabel("rotation (rad)" if curve.kind == "hinge" else "extension (mm)")
    ax.set_ylabel("moment (N mm)" if curve.kind == "hinge" else "force (N)")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return Path(path)


def plot_calibration(fits: dict, path) -> Path:
    """FEM force-approach against the fitted linear spring and power law, per contact."""
    plt, fig, axes = _figure(len(fits))
    for ax, (case, fit) in zip(axes, fits.items(), strict=True):
        d, f = fit["approach_mm"], fit["force_n"]
        ax.plot(d * 1e3, f, "o", label="FEM")
        ax.plot(d * 1e3, fit["k_n_per_mm"] * d, "-",
                label=f"linear k={fit['k_n_per_mm']:.4g} N/mm "
                      f"(max {100 * fit['max_rel_error']:.1f} %)")
        ax.plot(d * 1e3, fit["power_prefactor"] * d ** fit["power_exponent"], "--",
                label=f"power law n={fit['power_exponent']:.3f}")
        ax.set_xlabel("approach (µm)")
        ax.set_ylabel("force (N)")
        ax.set_title(case)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return Path(path)


def write_fields(fields, path) -> Path:
    """VTU files, one per load step, and a ParaView collection ``path`` (.pvd) over them.

    Point data: ``displacement_mm`` and ``contact_pressure_mpa``; cell data:
    ``von_mises_mpa``. (VTU rather than XDMF: meshio's XDMF needs h5py.)
    """
    import meshio

    path = Path(path).with_suffix(".pvd")
    path.parent.mkdir(parents=True, exist_ok=True)
    points = np.column_stack([fields.points, np.zeros(len(fields.points))])
    entries = []
    for k, load in enumerate(fields.loads):
        name = f"{path.stem}_{k:03d}.vtu"
        disp = np.column_stack([fields.displacement[k], np.zeros(len(points))])
        meshio.write(path.parent / name, meshio.Mesh(
            points, [("triangle", fields.triangles)],
            point_data={"displacement_mm": disp,
                        "contact_pressure_mpa": fields.contact_pressure[k]},
            cell_data={"von_mises_mpa": [fields.von_mises[k]]}))
        entries.append(f'    <DataSet timestep="{float(load)!r}" file="{name}"/>')
    path.write_text('<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1">\n'
                    "  <Collection>\n" + "\n".join(entries) + "\n  </Collection>\n</VTKFile>\n",
                    encoding="utf-8")
    log.info("fields -> %s", path)
    return path


def write_experiment(curve, out_dir, stem: str) -> list[Path]:
    """CSV, PNG and VTU/PVD of a contact or structure curve under ``out_dir``."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    files = [write_csv_rows(out / f"{stem}.csv", curve.rows())]
    plot = plot_structure if hasattr(curve, "kind") else plot_contact
    files.append(plot(curve, out / f"{stem}.png"))
    if curve.fields is not None:
        files.append(write_fields(curve.fields, out / f"{stem}.pvd"))
    return files


def write_curve(curve, out_dir, stem: str) -> list[Path]:
    """``<stem>.csv`` (``curve.rows()``) and, if the curve kept its fields,
    ``<stem>.pvd``, in ``out_dir`` (made if missing)."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    files = [write_csv_rows(out / f"{stem}.csv", curve.rows())]
    if curve.fields is not None:
        files.append(write_fields(curve.fields, out / f"{stem}.pvd"))
    return files
