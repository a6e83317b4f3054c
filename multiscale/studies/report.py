"""The files of a study: CSV per curve, VTU states, PNG figures and ``summary.md``.

Per realisation (under ``OUT/<configuration>/r<k>/``, written by the task that ran it,
:func:`write_configuration`): ``bulk.csv``, ``shear_<P>.csv``, ``compression.csv``,
``table.csv``, ``table.json`` (with its realisation and seed) and the VTU states
``start.vtu``, ``bulk_max_load.vtu`` and ``shear_<P>_max_force.vtu``, and every ramp
as a ParaView time series (``bulk.pvd``, ``shear_<P>.pvd``, one VTU per load step);
the shear files only for the sheared realisations. Per configuration (under
``OUT/<configuration>/``, when its last realisation is in, :func:`write_ensemble`): the
ensemble's ``table.csv`` and ``table.json`` (mean, standard deviation and count per
shear pressure, the seeds) and ``compression.csv`` (per pressure bin). For the study
(:func:`write_study`): the figures of ``[output] figures`` (``bulk.png``,
``shear.png``, ``single_disk.png``, ``g_over_b.png``), ``table.csv`` and ``table.json``
of every configuration's ensemble, and ``summary.md``.
"""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np

from multiscale.figures.study import (
    bulk_figure,
    g_over_b_figure,
    shear_figure,
    single_disk_figure,
)
from multiscale.io._atomic import write_atomic
from multiscale.io.csv import write_csv, write_csv_rows
from multiscale.io.json import write_json_atomic
from multiscale.io.vtu import write_ramp_pvd, write_state_vtu
from multiscale.ring.estimates import estimates_table
from multiscale.studies.analysis import (
    NETWORK_THRESHOLD_N,
    BulkCurve,
    ConfigurationAnalysis,
    ShearCurve,
)
from multiscale.studies.ensemble import EnsembleAnalysis, StudyAnalysis
from multiscale.studies.runner import RealisationRun
from multiscale.studies.trends import NEARLY_CONSTANT_SPREAD, POOR_FIT_R2

__all__ = ["FIGURE_WRITERS", "summary_text", "write_configuration", "write_ensemble",
           "write_study"]

log = logging.getLogger(__name__)

#: The figure writers by name (``[output] figures``).
FIGURE_WRITERS = {"bulk": bulk_figure, "shear": shear_figure,
                  "single_disk": single_disk_figure, "g_over_b": g_over_b_figure}


def _bulk_columns(bc: BulkCurve, e: float) -> dict:
    return {"pressure_mpa": bc.pressure_mpa, "pressure_over_E": bc.pressure_mpa / e,
            "tension_n": bc.tension_n, "cord_fraction": bc.cord_fraction,
            "area_strain": bc.area_strain, "B_over_E": bc.bulk_modulus_mpa / e,
            "loading": bc.loading, "rearranged": bc.rearranged,
            "dissipated_nmm": bc.dissipated_nmm}


def _shear_columns(sc: ShearCurve) -> dict:
    return {"force_n": sc.force_n, "stress_mpa": sc.stress_mpa, "strain": sc.strain,
            "strain_norm": sc.strain_norm, "a_mm": sc.a_mm, "b_mm": sc.b_mm,
            "ellipse_rms_mm": sc.ellipse_rms_mm, "ring_rotation_deg": sc.ring_rotation_deg,
            "loading": sc.loading, "rearranged": sc.rearranged,
            "dissipated_nmm": sc.dissipated_nmm}


def write_configuration(run: RealisationRun, analysis: ConfigurationAnalysis) -> list[Path]:
    """The CSV, JSON and VTU files of one realisation (in ``run.directory``); returns their
    paths."""
    d, model, e = run.directory, run.model, analysis.youngs_modulus_mpa
    files = [write_csv(d / "bulk.csv", _bulk_columns(analysis.bulk, e))]
    for sc, ramp in zip(analysis.shears, run.shears, strict=True):
        name = f"shear_{sc.pressure_mpa:g}"
        files.append(write_csv(d / f"{name}.csv", _shear_columns(sc)))
        top = int(np.argmax(sc.force_n))
        files.append(write_state_vtu(d / f"{name}_max_force.vtu", model, ramp.states[top],
                                     threshold_n=NETWORK_THRESHOLD_N))
    top = int(np.argmax(analysis.bulk.pressure_mpa))
    files.append(write_state_vtu(d / "bulk_max_load.vtu", model, run.bulk.states[top],
                                 threshold_n=NETWORK_THRESHOLD_N))
    files.append(write_state_vtu(d / "start.vtu", model, run.bulk.states[0],
                                 threshold_n=NETWORK_THRESHOLD_N))
    # every step of every ramp as a ParaView time series
    files.append(write_ramp_pvd(d / "bulk.pvd", model, run.bulk, NETWORK_THRESHOLD_N))
    for sc, ramp in zip(analysis.shears, run.shears, strict=True):
        files.append(write_ramp_pvd(d / f"shear_{sc.pressure_mpa:g}.pvd", model, ramp,
                                    NETWORK_THRESHOLD_N))
    c = analysis.compression
    if c is not None:
        files.append(write_csv(d / "compression.csv", {
            "p_min_mpa": c.bin_edges[:-1], "p_max_mpa": c.bin_edges[1:],
            "compression_fraction": c.fraction, "gamma_c": c.gamma_c, "gamma_r": c.gamma_r,
            "rearrangements": c.n_events, "steps": c.n_steps}))
    rows = [r.to_dict() for r in analysis.rows]
    files.append(write_csv_rows(d / "table.csv", rows))
    files.append(write_json_atomic(d / "table.json", {
        "name": run.name, "realisation": run.realisation, "sheared": run.sheared,
        "rows": rows, "model": model.describe(), "seed": run.seed,
        "as_built": run.as_built,
        "caveats": list(analysis.trends.caveats)}))
    return files


def _compression_columns(ensemble: EnsembleAnalysis) -> dict:
    c = ensemble.compression
    return {"p_min_mpa": c.bin_edges[:-1], "p_max_mpa": c.bin_edges[1:],
            "compression_fraction": c.fraction, "compression_fraction_std":
            ensemble.compression_std, "gamma_c": c.gamma_c, "gamma_r": c.gamma_r,
            "rearrangements": c.n_events, "steps": c.n_steps,
            "realisations": [c.n_ramps] * len(c.fraction)}


def write_ensemble(directory: Path, ensemble: EnsembleAnalysis) -> list[Path]:
    """The ensemble's ``table.csv``, ``table.json`` and ``compression.csv`` of one
    configuration (in ``directory``); returns their paths."""
    d = Path(directory)
    rows = [r.to_dict() for r in ensemble.rows]
    files = [write_csv_rows(d / "table.csv", rows)]
    if ensemble.compression is not None:
        files.append(write_csv(d / "compression.csv", _compression_columns(ensemble)))
    files.append(write_json_atomic(d / "table.json", {
        "name": ensemble.name, "realisations": {"bulk": ensemble.n_bulk,
                                                "shear": ensemble.n_shear},
        "seeds": list(ensemble.seeds), "rows": rows,
        "compression": None if ensemble.compression is None else
        ensemble.compression.to_dict(),
        "caveats": list(ensemble.trends.caveats)}))
    return files


def _g(value: float, fmt: str = ".3g") -> str:
    return f"{value:{fmt}}" if np.isfinite(value) else "n/a"


def _cell(row, name: str, ensemble: bool, fmt: str = ".3g") -> str:
    """A table cell: the mean, with ``± std`` in an ensemble."""
    value = row[name]
    if not ensemble or not np.isfinite(value.std):
        return _g(value.mean, fmt)
    return f"{_g(value.mean, fmt)} ± {_g(value.std, '.2g')}"


def _table_lines(confs, ensemble: bool) -> list[str]:
    """The table of the moduli per configuration and pressure (means ± standard deviations
    in an ensemble, with the realisations counted)."""
    header = ("| configuration | P (MPa) | P/E | B/E | G/E | G/B | R^2 of G | "
              "G fitted over F (N) |")
    if ensemble:
        header += " realisations (B, G) |"
    lines = [header, "|---|---|---|---|---|---|---|---|" + ("---|" if ensemble else "")]
    for c in confs:
        for r in c.rows:
            line = (f"| {c.name} | {r.mean('pressure_mpa'):g} | "
                    f"{r.mean('pressure_over_E'):.3g} | {_cell(r, 'B_over_E', ensemble)} | "
                    f"{_cell(r, 'G_over_E', ensemble)} | {_cell(r, 'G_over_B', ensemble)} | "
                    f"{_g(r.mean('G_fit_r2'), '.2f')} | {r.mean('G_f_min_n'):.3g}-"
                    f"{r.mean('G_f_max_n'):.3g} |")
            if ensemble:
                line += f" {r['B_over_E'].n}, {r['G_over_E'].n} |"
            lines.append(line)
    return lines


def summary_text(title: str, seconds: float, reused: int, n_ramps: int,
                 analysis: StudyAnalysis, figures: tuple[str, ...]) -> str:
    """The text of ``summary.md``.

    With one realisation per configuration its tables and verdict are those of before
    the ensembles, word for word; with more, every modulus is the ensemble's mean ± its
    standard deviation and the verdict counts the realisations. The realisations and
    their seeds close it.
    """
    confs = analysis.configurations
    ensemble = any(c.n_bulk > 1 for c in confs)
    reuse = f"; {reused} of {n_ramps} ramps read back from an earlier run" if reused else ""
    lines = [f"# {title}", "",
             f"Computed in {seconds:.1f} s{reuse}. Pressures and moduli over the particles' "
             "Young's modulus E; B is the local slope dP/d(area strain) on the loading "
             "branch at the pressure of each shear ramp; G the slope of F/(2Rh) against the "
             "cavity's affine shear strain (signed along the imposed shear; for a circular "
             "start the paper's (a - b)/(sqrt 2 r)) between the force window's limits, or, "
             "where the reaction never reaches the window, the small-strain slope up to half "
             "the largest reaction (last column)."
             + (" Each configuration is an ensemble of as-built realisations (each its own "
                "seeded imperfection and random fill): every modulus is the mean ± the "
                "sample standard deviation over them, B over all of them, G and G/B over "
                "the sheared ones (the mean of each realisation's G/B); the last column "
                "counts the values." if ensemble else ""), ""]
    lines += _table_lines(confs, ensemble)
    lines += ["", "## Trends against P", "",
              "A quantity falls (rises) when it falls (rises) from every pressure to the next; "
              "otherwise it is mixed, and the least-squares slope (per unit of P/E) says where "
              "it leans. The spread of G is max - min, and that over |mean G|."
              + (" Trends of the ensemble mean." if ensemble else ""), "",
              "| configuration | G/E vs P/E | B/E vs P/E | G/B vs P/E | G/E spread "
              "(max - min; over abs(mean)) |", "|---|---|---|---|---|"]
    for c in confs:
        t = c.trends.mean
        lines.append(f"| {c.name} | {t.g.describe()} | {t.b.describe()} | "
                     f"{t.g_over_b.describe()} | {_g(t.g.spread)}; "
                     f"{_g(t.g.relative_spread)} |")
    lines += ["", "## Verdict on the paper's four trends", "",
              "Paper: G falls with P, B mostly rises, G/B falls for every configuration, G "
              f"nearly constant for the 45 mm single disk ((max - min)/|mean| < "
              f"{NEARLY_CONSTANT_SPREAD:g})."
              + (" A claim is judged on the ensemble mean of each configuration, and the "
                 "same test on every realisation says in how many it holds (B over all "
                 "realisations, G over the sheared ones)." if ensemble else ""), ""]
    lines += [f"- {claim.line()}." for claim in analysis.verdict.claims]
    rows = [r for c in confs for a in c.sheared for r in a.rows]
    g = np.array([r.G_over_E for r in rows], dtype=float)
    r2 = np.array([r.G_fit_r2 for r in rows], dtype=float)
    if np.any(np.isfinite(r2)):
        over = " (every sheared realisation)" if ensemble else ""
        lines.append(f"- Quality of the G fits{over}: {int(np.sum(g < 0))} of {len(g)} "
                     f"negative, {int(np.sum(r2 < POOR_FIT_R2))} with R^2 < {POOR_FIT_R2:g}; "
                     f"median R^2 {np.nanmedian(r2):.2f} (range {np.nanmin(r2):.2f}-"
                     f"{np.nanmax(r2):.2f}).")
    if ensemble:
        lines += ["", "In the ensemble mean (yes/no) and in k of n realisations:", ""]
        lines += analysis.verdict.table_lines()
    lines += _endings_lines(confs)
    lines += _estimate_lines(confs)
    caveats = analysis.verdict.caveats
    if caveats:
        lines += ["", "## Caveats", ""] + [f"- {c.removeprefix('caveat: ')}" for c in caveats]
    lines += ["", "## Realisations", "",
              "Realisation k of a configuration is the ring as built with seed k (its "
              "imperfection and its random fill); realisation 0's seed is 1000 x the "
              "study's seed + the configuration's own, the others derived from those and "
              "k (`StudySpec.seed_of`). The first ones of each configuration are sheared.",
              "", "| configuration | realisations | sheared | seeds |", "|---|---|---|---|"]
    for c in confs:
        lines.append(f"| {c.name} | {c.n_bulk} | {c.n_shear} | "
                     f"{', '.join(str(s) for s in c.seeds)} |")
    pngs = ", ".join(f"`{name}.png`" for name in figures) or "none"
    lines += ["", f"Files: figures {pngs}; `table.csv` and `table.json` (every "
              "configuration's ensemble); per configuration its ensemble's `table.csv`, "
              "`table.json` and `compression.csv`, and per realisation (`r0/`, `r1/`, ...) "
              "`bulk.csv`, `shear_P.csv`, `compression.csv`, `table.csv`, `table.json`, "
              "ramps as JSON, VTU states (`start.vtu`, `bulk_max_load.vtu`, "
              "`shear_P_max_force.vtu`) and every ramp as a ParaView time series "
              "(`bulk.pvd`, `shear_P.pvd`).", ""]
    return "\n".join(lines)


def shear_endings(conf) -> dict[str, int]:
    """How the loading of ``conf``'s shear ramps ended (every sheared realisation): the
    count of each :attr:`multiscale.ring.ramp.Ramp.ended` (its reason, before any ``:``)."""
    counts: dict[str, int] = {}
    for run in conf.sheared:
        for curve in run.shears:
            reason = curve.ended.split(":")[0] or "not recorded"
            counts[reason] = counts.get(reason, 0) + 1
    return dict(sorted(counts.items()))


def _endings_lines(confs) -> list[str]:
    """The table of how the shear ramps' loading ended, per configuration."""
    endings = {c.name: shear_endings(c) for c in confs}
    if not any(endings.values()):
        return []
    lines = ["", "## How the shear ramps ended", "",
             "The loading of a shear ramp ends at the largest force (`force`), at the "
             "largest travel (`displacement`), where its reaction stops rising (`plateau`: "
             "with friction, the ring slides on its sheet), or at the last converged state "
             "before a step that collapsed (`collapse`) or that FIRE did not converge "
             "(`not converged`); G is fitted on the loading branch up to there.", "",
             "| configuration | ramps | endings |", "|---|---|---|"]
    for name, counts in endings.items():
        text = ", ".join(f"{k} {v}" for k, v in counts.items())
        lines.append(f"| {name} | {sum(counts.values())} | {text} |")
    return lines


def _estimate_lines(confs) -> list[str]:
    """The measured moduli at the lowest shear pressure beside the hand estimates."""
    lines = ["", "## Hand estimates", "",
             "Each modulus at the lowest shear pressure beside its hand estimates "
             "(`multiscale.ring.estimates`: the outer hoop t/(2R), both hoops, the hinged "
             "outer wall flattening, the walls as pinned beams loaded by the disks, the "
             "contacts in series); a ratio outside [0.5, 2] is flagged.", "",
             "| configuration | estimate | modulus | estimate/E | measured/E | ratio | |",
             "|---|---|---|---|---|---|---|"]
    for c in confs:
        if c.estimates is None or not c.rows:
            continue
        row = c.rows[0]
        measured = {k: v for k, v in (("B_over_E", row.mean("B_over_E")),
                                      ("G_over_E", row.mean("G_over_E")))
                    if np.isfinite(v)}
        for e in estimates_table(c.estimates, measured):
            lines.append(f"| {c.name} | {e['name']} | {e['modulus']} | "
                         f"{_g(e['estimate_over_e'])} | {_g(e['measured_over_e'])} | "
                         f"{_g(e['ratio'])} | {'flagged' if e['flag'] else ''} |")
    lines += ["", "Why the flagged ones differ:", ""]
    for c in confs:
        if c.estimates is None or not c.rows:
            continue
        row = c.rows[0]
        contacts = row.mean("disk_wall_contacts")
        if contacts == 0:
            lines.append(f"- {c.name}: at {row.mean('pressure_mpa'):g} MPa no disk touches a "
                         "wall on "
                         "the bulk ramp, so B is the empty ring's: its estimate is "
                         "hinge_empty (the hinged outer wall flattening between its radial "
                         "walls, with the hoops); the hoops alone miss that the outer "
                         "wall's shortening reaches the cavity only through the hinges, and "
                         "the disk-path estimates (beam_outer, contacts_series, "
                         "ring_estimate) assume disks that carry the load.")
        else:
            lines.append(f"- {c.name}: {contacts:g} disk-wall contacts carry "
                         "the load at the lowest pressure: ring_estimate (the disk path in "
                         "parallel with the empty ring) is the estimate; a single path "
                         "(hoops, one beam, the contact chain) bounds it.")
        plateau = c.first.sheet_plateau_n
        if plateau is None:
            lines.append(f"- {c.name}: G is set by the hinges of a ring that is not jammed "
                         "(shear_estimate, a homogeneous-shear estimate, to a factor of "
                         "about 2); the frictionless ring turns on its hinges rather than "
                         "shearing its cells, which the estimate does not follow.")
            continue
        tops = [float(np.max(r.shears[0].force_n)) for r in c.sheared if r.shears]
        top = f"{np.mean(tops):.3g} N" if tops else "not measured"
        walls = c.first.sheet_walls_plateau_n
        lines.append(f"- {c.name}: G is set by the sheet's drag, not by the hinges "
                     "(shear_estimate counts the hinges only): the ring slides on its "
                     f"sheet, the largest reaction at the lowest pressure is {top} (mean "
                     "of the sheared realisations) against the hand estimate of the "
                     "sliding ring, (2/pi) mu_s W = "
                     f"{plateau:.3g} N (the ring turning about its clamp, its weight "
                     "dragged at a mean arm 4R/pi, pulled at 2R), or "
                     f"{walls:.3g} N for the walls alone (disks that touch no wall are "
                     "left behind); G is the small-strain slope of the drag's stick "
                     "springs and the hinges up to half of it.")
    return lines


def drawn_figures(analysis: StudyAnalysis, figures: tuple[str, ...]) -> tuple[str, ...]:
    """The figures of ``figures`` that the study has something for (``single_disk``: only
    with a configuration of one disk per cell)."""
    singles = any(c.single_disk_mm is not None for c in analysis.configurations)
    return tuple(f for f in figures if f != "single_disk" or singles)


def write_study(out: Path, title: str, seconds: float, reused: int, n_ramps: int,
                analysis: StudyAnalysis, figures: tuple[str, ...]) -> list[Path]:
    """The figures named in ``figures``, the ensemble table of every configuration
    (``table.csv``, ``table.json``) and ``summary.md`` under ``out``."""
    out = Path(out)
    figures = drawn_figures(analysis, figures)
    files = [FIGURE_WRITERS[name](analysis.configurations, out / f"{name}.png")
             for name in figures]
    rows = [{"configuration": c.name, **r.to_dict()} for c in analysis.configurations
            for r in c.rows]
    files.append(write_csv_rows(out / "table.csv", rows))
    files.append(write_json_atomic(out / "table.json", analysis.table()))
    text = summary_text(title, seconds, reused, n_ramps, analysis, figures)
    files.append(write_atomic(out / "summary.md", lambda fh: fh.write(text)))
    log.info("wrote %d files under %s", len(files), out)
    return files
