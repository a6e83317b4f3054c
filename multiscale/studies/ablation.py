"""The ablation table: which ingredient of the ring as built controls which modulus.

The 7-particle ring as built (beams, wall contact, friction and the sheet's drag, the
seeded 0.3 mm imperfection, FEM-calibrated power-law contacts and hinges, under the
cord) is the reference; each :data:`VARIANTS` entry switches one ingredient. For each,
at two pressures, B/E (the bulk ramp's local slope), G/E (the displacement-driven
shear from the bulk state at that pressure, fitted between 2 and 10 N, or the small-
strain slope where the reaction stays below 2 N: the window is reported) and G/B.

Every variant is written to ``OUT/<name>.json`` (atomically) as it is done and read
back by a rerun, so the table resumes where it stopped. ``benchmarks/ablation.py`` runs
it and writes ``studies/results/ablation/``.
"""

from __future__ import annotations

import json
import logging
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from multiscale.calibration import PLA_YOUNGS_MPA
from multiscale.io.json import write_json_atomic
from multiscale.ring import Fill, Friction, RingModel, bulk_loads, quasi_static
from multiscale.ring.calibrated import StiffnessChoice
from multiscale.ring.ramp import shear_by_displacement
from multiscale.ring.structure import AsBuilt
from multiscale.studies._checks import slug
from multiscale.studies.analysis import bulk_curve, fit_shear, shear_curve

__all__ = ["ABLATION_VERSION", "VARIANTS", "Variant", "markdown_table", "measure",
           "measure_variant", "run_ablation"]

log = logging.getLogger(__name__)

N7 = "studies/packings/N7/packings.json:0"


@dataclass(frozen=True)
class Variant:
    """One ingredient switched: ``as_built``, ``friction``, ``stiffness`` changes
    (dicts of fields) and the bulk load; ``k_theta_factor`` scales the calibrated
    hinge stiffness."""

    name: str
    as_built: tuple = ()
    friction: tuple = ()
    stiffness: tuple = ()
    k_theta_factor: float | None = None
    load: str = "cord"


VARIANTS = (
    Variant("reference (as built)"),
    Variant("hinged bars, no bending", as_built=(("segment_length_mm", None),)),
    Variant("no wall contact", as_built=(("wall_contact", False),)),
    Variant("frictionless contacts", friction=(("mu_pp", 0.0), ("mu_pw", 0.0))),
    Variant("no substrate drag", friction=(("substrate_mu", 0.0),)),
    Variant("no friction at all", friction=(("mu_pp", 0.0), ("mu_pw", 0.0),
                                            ("substrate_mu", 0.0))),
    Variant("imperfection 0 mm", as_built=(("imperfection_mm", 0.0),)),
    Variant("imperfection 0.1 mm", as_built=(("imperfection_mm", 0.1),)),
    Variant("imperfection 1 mm", as_built=(("imperfection_mm", 1.0),)),
    Variant("free hinges (k_theta = 0)", k_theta_factor=0.0),
    Variant("hinges 2 x k_theta", k_theta_factor=2.0),
    Variant("linear contacts", stiffness=(("contact_law", "linear"),)),
    Variant("pressure instead of cord", load="pressure"),
    # a what-if, not a physical variant of the print: the ring's walls and hinges ten
    # times softer than its disks (E_w = E / 10), whether loaded disks change the trends
    Variant("what if: walls and hinges 10 x softer", stiffness=(
        ("wall_youngs_modulus_mpa", PLA_YOUNGS_MPA / 10),)),
)


def build(variant: Variant, fill: str = N7, seed: int = 0) -> RingModel:
    """The 7-particle ring (or ``fill``) as built with ``variant``'s change."""
    as_built = replace(AsBuilt(seed=seed), **dict(variant.as_built))
    friction = replace(Friction(), **dict(variant.friction))
    choice = replace(StiffnessChoice(), **dict(variant.stiffness))
    if variant.k_theta_factor is not None:
        k = RingModel.build(fill=fill, stiffness=choice).stiffness.k_theta_nmm_per_rad
        choice = replace(choice, overrides=(("k_theta_nmm_per_rad",
                                             variant.k_theta_factor * k),))
    return RingModel.build(fill=Fill.parse(fill, seed=seed), stiffness=choice,
                           as_built=as_built, friction=friction)


def measure(model: RingModel, pressures_mpa=(0.01, 0.04), load: str = "cord",
            max_pressure_mpa: float = 0.05, bulk_steps: int = 10, shear_steps: int = 6,
            max_force_n: float = 12.0, window_n=(2.0, 10.0),
            max_displacement_mm: float = 3.0) -> list[dict]:
    """B/E, G/E and G/B of ``model`` at each pressure (one row each).

    The shear travels at most ``max_displacement_mm`` (3 mm: a strain of about 0.02,
    past the paper's G fits' onset) to keep the table to minutes a variant.
    """
    ring = model.ring
    scale = ring.outer_radius * ring.height if load == "cord" else 1.0
    loads = bulk_loads(max_pressure_mpa * scale, bulk_steps, unload=False, kind=load,
                       through=[p * scale for p in pressures_mpa])
    bulk = quasi_static(model, loads, label=f"ablation {load}", stop_on_failure=True)
    e = model.stiffness.youngs_modulus_mpa
    pe = bulk.column("pressure_equivalent_mpa")
    rows = []
    if len(bulk.steps) < 3:
        bc = None
    else:
        bc = bulk_curve(model, bulk)
    for p in pressures_mpa:
        if bc is None or pe[-1] < p * (1.0 - 1e-9):
            # the bulk ramp ended below this pressure: a result of the table, not a gap
            rows.append({"pressure_mpa": float(p), "P_over_E": float(p / e),
                         "B_over_E": float("nan"), "area_strain": float("nan"), "n_pp": -1,
                         "n_pw": -1, "G_over_E": float("nan"), "G_over_B": float("nan"),
                         "G_window_n": None, "shear_ended": "not reached: bulk " + (
                             bulk.ended[:80] or "too short"),
                         "max_shear_force_n": float("nan"),
                         "bulk_reached_mpa": float(pe[-1])})
            continue
        i = int(np.argmin(np.abs(pe - p)))
        row = {"pressure_mpa": float(pe[i]), "P_over_E": float(pe[i] / e),
               "B_over_E": float(bc.bulk_modulus_mpa[i] / e), "area_strain":
               float(bc.area_strain[i]), "n_pp": bulk.steps[i].n_pp,
               "n_pw": bulk.steps[i].n_pw}
        try:
            shear = shear_by_displacement(model, bulk.states[i],
                                          replace(bulk.steps[i].load, shear_force_n=0.0),
                                          max_force_n, shear_steps, unload=False,
                                          max_displacement_mm=max_displacement_mm,
                                          history=bulk.history(i), label=f"ablation P={p:g}")
            fit, used = fit_shear(shear_curve(model, shear), window_n)
            g = float("nan") if fit is None else fit.modulus
            row.update(G_over_E=g / e, G_over_B=g / float(bc.bulk_modulus_mpa[i]),
                       G_window_n=list(used), shear_ended=shear.ended[:60],
                       max_shear_force_n=float(shear.column("shear_force_n").max()))
        except Exception as exc:  # noqa: BLE001 - a failed shear is a result of the table
            log.warning("shear at %g MPa failed: %s", p, exc)
            row.update(G_over_E=float("nan"), G_over_B=float("nan"), G_window_n=None,
                       shear_ended=f"failed: {type(exc).__name__}: {str(exc)[:80]}",
                       max_shear_force_n=float("nan"))
        rows.append(row)
    return rows


#: Version of the table's recipe, part of every variant's key (2: a frictional shear
#: ends on its plateau, :data:`multiscale.ring.ramp.PLATEAU_FRACTION`; a bulk ramp that
#: fails ends there, its pressures above are rows "not reached").
ABLATION_VERSION = 2


def _key(variant: Variant, settings: dict) -> dict:
    return {"variant": variant.name, "version": ABLATION_VERSION,
            "settings": {k: list(x) if isinstance(x, tuple) else x for k, x in settings.items()}}


def measure_variant(out, variant: Variant, settings: dict) -> list[dict]:
    """Measure one variant and write ``OUT/<slug>.json`` (a task of the executors)."""
    model = build(variant)
    rows = measure(model, load=variant.load, **settings)
    write_json_atomic(Path(out) / f"{slug(variant.name)}.json",
                      {"key": _key(variant, settings), "rows": rows, "model": model.describe()})
    return rows


def run_ablation(out, variants=VARIANTS, progress: bool = False, workers: int = 1,
                 **settings) -> dict:
    """Every variant's rows, reusing ``OUT/<name>.json`` written by an earlier run with the
    same settings; the others measured on ``workers`` local processes (one variant a
    task: the rows do not depend on the number of workers)."""
    from multiscale.parallel import make_executor

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    table: dict = {}
    todo = []
    for v in variants:
        path = out / f"{slug(v.name)}.json"
        if path.exists():
            data = json.loads(path.read_text(encoding="utf-8"))
            if data.get("key") == _key(v, settings):
                table[v.name] = data["rows"]
                continue
        todo.append(v)
    bar = None
    if progress and todo:
        from tqdm import tqdm

        bar = tqdm(total=len(todo), desc="ablation", unit="variant")
    executor = make_executor(min(workers, max(len(todo), 1)))
    try:
        for i, rows in executor.map_unordered(measure_variant,
                                              ((out, v, settings) for v in todo)):
            table[todo[i].name] = rows
            if bar is not None:
                bar.update(1)
    finally:
        executor.close()
        if bar is not None:
            bar.close()
    return {v.name: table[v.name] for v in variants}


def markdown_table(table: dict) -> str:
    """The table as Markdown: one row per variant, B/E, G/E, G/B at each pressure."""
    names = list(table)
    pressures = [r["pressure_mpa"] for r in table[names[0]]]
    head = "| variant | " + " | ".join(f"B/E, G/E, G/B at {p:.3g} MPa" for p in pressures) + " |"
    lines = [head, "|---" * (len(pressures) + 1) + "|"]
    for n in names:
        cells = []
        for r in table[n]:
            if "bulk_reached_mpa" in r:
                cells.append(f"not reached (the bulk ramp stops at "
                             f"{r['bulk_reached_mpa']:.3g} MPa: "
                             f"{r['shear_ended'].split(':')[1].strip()})")
                continue
            flag = "" if r.get("G_window_n") in (None, [2.0, 10.0]) else " (small strain)"
            cells.append(f"{r['B_over_E']:.3g}, {r['G_over_E']:.3g}{flag}, "
                         f"{r['G_over_B']:.3g}")
        lines.append(f"| {n} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"
