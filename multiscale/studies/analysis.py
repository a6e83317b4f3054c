r"""Measurements of a study's ramps and its outputs: CSV, PNG, VTU, ``summary.md``.

Uses :mod:`multiscale.measure` for the area strain, the local-slope B, the
ellipse fit, the shear strain and stress, the G fit in a force window and the
compression/rearrangement split.

Shear strain: the paper's :math:`\gamma = (a - b)/(\sqrt2 r)` assumes a
circular cavity when the shear starts. After a bulk ramp the cavity is already
slightly elliptical, and under the tangential force the whole ring turns by
tens of degrees about its fixed cell, so the change of the fitted ellipse mixes
the turn of the initial ellipticity into the strain (it fell while the force
rose, and G came out negative). The strain is instead that of the affine map
fitted from the cavity nodes at the start of the shear to the current ones
(:func:`multiscale.measure.signed_shear_strain`): :math:`\mathrm{dev}(U - I)`
with :math:`U` the right stretch, along the direction of the first sheared
step. For a circular start its norm is the paper's formula exactly; it is blind
to the ring's rigid turn (reported as ``ring_rotation_deg``) and it goes down
when the cavity shears back, so a reversal shows instead of hiding in ``|.|``.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

from multiscale.errors import MultiscaleError
from multiscale.measure import (
    affine_fit,
    affine_shear_strain,
    area_strain,
    bulk_modulus,
    compression_fraction,
    fit_ellipse,
    shear_modulus,
    shear_stress,
    signed_shear_strain,
)

__all__ = ["analyse_configuration", "bulk_curve", "shear_curve", "trends", "write_outputs"]


def _networks(model, ramp, threshold=1e-4):
    out = []
    for x in ramp.states:
        c = model.contacts(x, threshold_n=threshold)
        out.append((frozenset(map(tuple, c["pp"].tolist())),
                    frozenset(map(tuple, c["pw"].tolist()))))
    return out


def bulk_curve(model, ramp, a0=None) -> dict:
    """Pressure, tension, strain and B along a bulk ramp (arrays); ``up`` marks loading."""
    p = ramp.column("pressure_equivalent_mpa")
    a = ramp.column("cavity_area_mm2")
    a0 = a[0] if a0 is None else a0
    strain = area_strain(a0, a)
    top = int(np.argmax(ramp.column("cord_tension_n") + ramp.column("pressure_mpa")))
    up = np.zeros(len(p), dtype=bool)
    up[: top + 1] = True
    b = np.full(len(p), np.nan)
    if top >= 2:
        try:
            b[: top + 1] = bulk_modulus(p[: top + 1], strain[: top + 1],
                                        window=min(5, top + 1)).modulus
        except MultiscaleError:
            pass
    return {"pressure_mpa": p, "tension_n": ramp.column("cord_tension_n"),
            "cord_fraction": ramp.column("cord_fraction"), "area_strain": strain,
            "B_mpa": b, "up": up, "rearranged": ramp.column("rearranged"),
            "dissipated_nmm": ramp.column("dissipated_nmm")}


def ring_rotation_deg(model, ramp) -> np.ndarray:
    """Rigid turn of the ring (all wall nodes) since the start of ``ramp``, degrees."""
    nodes = np.asarray(ramp.states)[:, : model.n_nodes]
    out = []
    for x in nodes:
        f, _ = affine_fit(nodes[0], x)
        u, _, vt = np.linalg.svd(f)
        r = u @ vt
        out.append(math.degrees(math.atan2(r[1, 0], r[0, 0])))
    return np.array(out)


def shear_curve(model, ramp) -> dict:
    """Force, stress, strain (signed affine, and its norm), ellipse and turn along a shear ramp.

    ``strain`` is :func:`multiscale.measure.signed_shear_strain` of the cavity nodes
    against the first state of the ramp (see the module docstring); ``a_mm``, ``b_mm``
    are the fitted ellipse's semi-axes, kept for comparison with the paper's formula.
    """
    n = model.ring.n_cells
    cavity = np.asarray(ramp.states)[:, :n]
    fits = [fit_ellipse(x) for x in cavity]
    strain, _ = signed_shear_strain(cavity)
    force = ramp.column("shear_force_n")
    top = int(np.argmax(force))
    up = np.zeros(len(force), dtype=bool)
    up[: top + 1] = True
    return {"force_n": force, "stress_mpa": shear_stress(force, model.ring.outer_radius,
                                                          model.ring.height),
            "strain": strain, "strain_norm": affine_shear_strain(cavity),
            "a_mm": np.array([f.semi_major for f in fits]),
            "b_mm": np.array([f.semi_minor for f in fits]),
            "ellipse_rms_mm": np.array([f.rms_residual for f in fits]),
            "ring_rotation_deg": ring_rotation_deg(model, ramp), "up": up,
            "rearranged": ramp.column("rearranged"),
            "dissipated_nmm": ramp.column("dissipated_nmm")}


def analyse_configuration(study, model, bulk, shears, conf=None) -> tuple:
    """One row per shear pressure: P, B, G, G/B (MPa and over E)."""
    e = model.stiffness.youngs_modulus_mpa
    bc = bulk_curve(model, bulk)
    window = study.shear_settings(conf)["force_window_n"]
    rows = []
    up = np.flatnonzero(bc["up"])
    for ramp in shears:
        p = ramp.steps[0].pressure_mpa
        i = up[int(np.argmin(np.abs(bc["pressure_mpa"][up] - p)))]
        b = float(bc["B_mpa"][i])
        sc = shear_curve(model, ramp)
        sel = sc["up"]
        try:
            fit = shear_modulus(sc["force_n"][sel], sc["strain"][sel], sc["stress_mpa"][sel],
                                float(window[0]), float(window[1]))
            g, r2, npts = fit.modulus, fit.r_squared, fit.n_points
        except MultiscaleError:
            g, r2, npts = float("nan"), float("nan"), 0
        rows.append({"pressure_mpa": p, "pressure_over_E": p / e, "B_mpa": b, "B_over_E": b / e,
                     "G_mpa": g, "G_over_E": g / e, "G_over_B": g / b if b else float("nan"),
                     "G_fit_r2": r2, "G_fit_points": npts,
                     "ring_rotation_deg": float(sc["ring_rotation_deg"][sel][-1]),
                     "shear_rearrangements": int(np.sum(ramp.column("rearranged")[1:]))})
    return tuple(rows)


# ------------------------------------------------------------------- trends
def _slope(x, y):
    ok = np.isfinite(x) & np.isfinite(y)
    if ok.sum() < 2:
        return float("nan")
    return float(np.polyfit(x[ok], y[ok], 1)[0])


def trends(rows) -> dict:
    """Signs of the trends against P of G, B and G/B, and G's relative spread."""
    p = np.array([r["pressure_over_E"] for r in rows])
    g = np.array([r["G_over_E"] for r in rows])
    b = np.array([r["B_over_E"] for r in rows])
    gb = np.array([r["G_over_B"] for r in rows])
    db = np.diff(b)
    fin = np.isfinite(g)
    spread = float(np.ptp(g[fin]) / np.mean(g[fin])) if fin.sum() >= 2 else float("nan")
    return {"G_slope": _slope(p, g), "B_slope": _slope(p, b), "GB_slope": _slope(p, gb),
            "B_rises_fraction": float(np.mean(db[np.isfinite(db)] > 0)) if len(db) else
            float("nan"), "G_relative_spread": spread}


# ------------------------------------------------------------------- outputs
def _write_csv(path: Path, columns: dict) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    names = list(columns)
    n = len(next(iter(columns.values())))
    with open(path, "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(names)
        for i in range(n):
            w.writerow([_fmt(columns[k][i]) for k in names])
    return path


def _fmt(v):
    if isinstance(v, (bool, np.bool_)):
        return int(v)
    if isinstance(v, (int, np.integer)):
        return int(v)
    return repr(float(v))


def read_csv(path) -> dict:
    """A CSV of :func:`write_outputs` back as float arrays by column."""
    with open(path, encoding="utf-8") as fh:
        rows = list(csv.reader(fh))
    return {name: np.array([float(r[i]) for r in rows[1:]]) for i, name in enumerate(rows[0])}


def write_outputs(result) -> list[Path]:
    """CSV per curve, PNG per figure, VTU of selected states, and ``summary.md``."""
    from multiscale.io.vtu import write_state_vtu

    files = []
    curves = {}
    for conf in result.configurations:
        model, e = conf.model, conf.model.stiffness.youngs_modulus_mpa
        d = conf.directory
        bc = bulk_curve(model, conf.bulk)
        files.append(_write_csv(d / "bulk.csv", {
            "pressure_mpa": bc["pressure_mpa"], "pressure_over_E": bc["pressure_mpa"] / e,
            "tension_n": bc["tension_n"], "cord_fraction": bc["cord_fraction"],
            "area_strain": bc["area_strain"], "B_over_E": bc["B_mpa"] / e,
            "loading": bc["up"], "rearranged": bc["rearranged"],
            "dissipated_nmm": bc["dissipated_nmm"]}))
        shear_curves = []
        for ramp in conf.shears:
            sc = shear_curve(model, ramp)
            p = ramp.steps[0].pressure_mpa
            shear_curves.append((p, sc))
            files.append(_write_csv(d / f"shear_{p:g}.csv", {
                "force_n": sc["force_n"], "stress_mpa": sc["stress_mpa"],
                "strain": sc["strain"], "strain_norm": sc["strain_norm"],
                "a_mm": sc["a_mm"], "b_mm": sc["b_mm"], "ellipse_rms_mm": sc["ellipse_rms_mm"],
                "ring_rotation_deg": sc["ring_rotation_deg"], "loading": sc["up"],
                "rearranged": sc["rearranged"], "dissipated_nmm": sc["dissipated_nmm"]}))
            top = int(np.argmax(sc["force_n"]))
            files.append(write_state_vtu(d / f"shear_{p:g}_max_force.vtu", model,
                                         ramp.states[top], threshold_n=1e-4))
        top = int(np.argmax(bc["pressure_mpa"]))
        files.append(write_state_vtu(d / "bulk_max_load.vtu", model, conf.bulk.states[top],
                                     threshold_n=1e-4))
        files.append(write_state_vtu(d / "start.vtu", model, conf.bulk.states[0],
                                     threshold_n=1e-4))
        up = bc["up"]
        p_up = bc["pressure_mpa"][up]
        edges = np.linspace(0.0, max(float(p_up.max()), 1e-12), 6)
        try:
            frac = compression_fraction(p_up, bc["area_strain"][up],
                                        _networks(model, conf.bulk)[: int(up.sum())], edges)
        except MultiscaleError:
            frac = None
        curves[conf.name] = (bc, shear_curves, frac, e)
        rows = conf.rows
        files.append(_write_csv(d / "table.csv", {k: [r[k] for r in rows] for k in rows[0]}))
    files += _figures(result, curves)
    files.append(_summary(result, curves))
    return files


def _figures(result, curves) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = result.out
    files = []
    fig, ax = plt.subplots(1, 3, figsize=(15, 4.2))
    for name, (bc, _, frac, e) in curves.items():
        load = bc["tension_n"] if bc["tension_n"].any() else bc["pressure_mpa"]
        ax[0].plot(bc["area_strain"], load, ".-", label=name)
        ax[1].plot(bc["pressure_mpa"][bc["up"]] / e, bc["B_mpa"][bc["up"]] / e, ".-", label=name)
        if frac is not None:
            mids = 0.5 * (frac.bin_edges[1:] + frac.bin_edges[:-1]) / e
            ax[2].bar(mids, np.nan_to_num(frac.fraction), width=0.8 * np.diff(frac.bin_edges) / e
                      / max(len(curves), 1), alpha=0.6, label=name)
    ax[0].set(xlabel="area strain", ylabel="cord tension T (N) or P (MPa)", title="bulk ramp")
    ax[1].set(xlabel="P / E", ylabel="B / E", title="bulk modulus")
    ax[2].set(xlabel="P / E", ylabel="<g_C> / (<g_C> + <g_R>)", title="compression fraction")
    for a in ax:
        a.legend(fontsize=7)
    fig.tight_layout()
    files.append(out / "bulk.png")
    fig.savefig(files[-1], dpi=110)
    plt.close(fig)
    n = len(curves)
    fig, ax = plt.subplots(1, n + 1, figsize=(4.5 * (n + 1), 4.2), squeeze=False)
    for k, (name, (_, shear_curves, _, _)) in enumerate(curves.items()):
        for p, sc in shear_curves:
            ax[0, k].plot(sc["strain"], sc["force_n"], ".-", label=f"P = {p:g} MPa")
        ax[0, k].set(xlabel="shear strain", ylabel="F (N)", title=name)
        ax[0, k].legend(fontsize=7)
    for conf in result.configurations:
        p = [r["pressure_over_E"] for r in conf.rows]
        ax[0, n].plot(p, [r["G_over_E"] for r in conf.rows], "o-", label=conf.name)
    ax[0, n].set(xlabel="P / E", ylabel="G / E", title="shear modulus")
    ax[0, n].legend(fontsize=7)
    fig.tight_layout()
    files.append(out / "shear.png")
    fig.savefig(files[-1], dpi=110)
    plt.close(fig)
    fig, ax = plt.subplots(figsize=(5.5, 4.2))
    for conf in result.configurations:
        ax.plot([r["pressure_over_E"] for r in conf.rows], [r["G_over_B"] for r in conf.rows],
                "o-", label=conf.name)
    ax.set(xlabel="P / E", ylabel="G / B", title="G / B")
    ax.legend(fontsize=7)
    fig.tight_layout()
    files.append(out / "g_over_b.png")
    fig.savefig(files[-1], dpi=110)
    plt.close(fig)
    return files


def _word(slope, falls="falls", rises="rises"):
    if not np.isfinite(slope):
        return "n/a"
    return falls if slope < 0 else rises


#: G counts as "nearly constant" when (max - min)/mean over the pressures is below this.
NEARLY_CONSTANT_SPREAD = 0.25


def verdict(configurations) -> list[str]:
    """Markdown lines: for each of the paper's four trends, where this model shows it."""
    names, t, fits = [], [], []
    for conf in configurations:
        names.append(conf.name)
        t.append(trends(conf.rows))
        fits += [(r["G_over_E"], r.get("G_fit_r2", float("nan"))) for r in conf.rows]

    def which(test):
        yes = [n for n, tr in zip(names, t, strict=True) if test(tr)]
        no = [n for n, tr in zip(names, t, strict=True) if not test(tr)]
        parts = ([f"yes: {', '.join(yes)}"] if yes else []) + ([f"no: {', '.join(no)}"]
                                                                 if no else [])
        return f"{len(yes)} of {len(names)} configurations ({'; '.join(parts)})"

    g = np.array([f[0] for f in fits], dtype=float)
    r2 = np.array([f[1] for f in fits], dtype=float)
    lines = [f"- G falls with P: {which(lambda tr: tr['G_slope'] < 0)}.",
             f"- B mostly rises with P (more than half the steps between pressures): "
             f"{which(lambda tr: tr['B_rises_fraction'] > 0.5)}.",
             f"- G/B falls with P for every configuration: "
             f"{which(lambda tr: tr['GB_slope'] < 0)}."]
    single = [(c.name, tr) for c, tr in zip(configurations, t, strict=True)
              if c.model.fill.kind == "single" and c.model.fill.diameter_mm == 45.0]
    if single:
        n, tr = single[0]
        lines.append(f"- G nearly constant for the 45 mm single disk ((max - min)/mean < "
                     f"{NEARLY_CONSTANT_SPREAD:g}): spread {tr['G_relative_spread']:.2f}, "
                     f"{'yes' if tr['G_relative_spread'] < NEARLY_CONSTANT_SPREAD else 'no'}.")
    if len(g):
        lines.append(f"- Quality of the G fits: {int(np.sum(g < 0))} of {len(g)} negative; "
                     f"median R^2 {np.nanmedian(r2):.2f} (range {np.nanmin(r2):.2f}-"
                     f"{np.nanmax(r2):.2f}).")
    return lines


def _summary(result, curves) -> Path:
    lines = [f"# {result.study.title}", "",
             f"Computed in {result.seconds:.1f} s. Pressures and moduli over the particles' "
             "Young's modulus E; B is the local slope dP/d(area strain) on the loading "
             "branch at the pressure of each shear ramp; G the slope of F/(2Rh) against the "
             "cavity's affine shear strain (signed; for a circular start the paper's "
             "(a - b)/(sqrt 2 r)) between the force window's limits.", "",
             "| configuration | P/E | B/E | G/E | G/B |", "|---|---|---|---|---|"]
    for conf in result.configurations:
        for r in conf.rows:
            lines.append(f"| {conf.name} | {r['pressure_over_E']:.3g} | {r['B_over_E']:.3g} | "
                         f"{r['G_over_E']:.3g} | {r['G_over_B']:.3g} |")
    lines += ["", "## Trends against P (does this frictionless DEM reproduce the paper?)", "",
              "Paper: G falls with P, B mostly rises, G/B falls for every configuration, G "
              "nearly constant for the 45 mm single disk.", "",
              "| configuration | G vs P | B vs P (share of rising steps) | G/B vs P | "
              "G spread (max-min)/mean |", "|---|---|---|---|---|"]
    for conf in result.configurations:
        t = trends(conf.rows)
        lines.append(f"| {conf.name} | {_word(t['G_slope'])} (slope {t['G_slope']:.3g}) | "
                     f"{_word(t['B_slope'])} ({t['B_rises_fraction']:.0%}) | "
                     f"{_word(t['GB_slope'])} (slope {t['GB_slope']:.3g}) | "
                     f"{t['G_relative_spread']:.2f} |")
    lines += ["", "## Verdict on the paper's four trends", ""] + verdict(result.configurations)
    lines += ["", "Files: `bulk.png`, `shear.png`, `g_over_b.png`; per configuration "
              "`bulk.csv`, `shear_P.csv`, `table.csv`, ramps as JSON, VTU states "
              "(`start.vtu`, `bulk_max_load.vtu`, `shear_P_max_force.vtu`).", ""]
    path = result.out / "summary.md"
    path.write_text("\n".join(lines), encoding="utf-8")
    return path
