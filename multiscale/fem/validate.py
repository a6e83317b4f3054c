"""The DEM held against the FEM: one cell with its disks under a pressure, and the ring
with one disk per cell under a cord or a pressure (issue 14).

:func:`validate_cell` runs the same cell, disks and pressures in the cell FEM
(:mod:`multiscale.fem.cell`: deformable PLA walls with their printed necks and deformable
disks, penalty contact) and in the ring DEM restricted to that cell
(:mod:`multiscale.ring.cell`: beams, hinges and FEM-calibrated contacts), and writes

- ``comparison.csv``: per pressure, the outer wall's mean inward displacement and the
  cell's area change in both, and every contact's force in both;
- ``curves.png``: those against P; ``forces.png``: DEM against FEM for every contact
  at every pressure (the parity plot);
- ``fem.pvd`` (+ VTU frames): the FEM's displacement, von Mises stress and contact
  pressure for ParaView; ``fem.csv``: its curve;
- ``summary.md``: the table at the largest pressure and the verdict against the
  targets: the area change within :data:`AREA_TOLERANCE` and every load-bearing
  contact force (at least :data:`LOAD_BEARING` of the largest) within
  :data:`FORCE_TOLERANCE`.

:func:`validate_ring` runs the ring with one disk per cell (or none) in the FEM's sector
and in the ring DEM (hinges at the nodes and at the necks) and writes ``comparison.csv``,
``curves.png``, ``fem.csv``, ``fem.pvd`` and ``summary.md`` (B within
:data:`B_TOLERANCE` where no wall has buckled).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from multiscale.errors import ParameterError

__all__ = ["AREA_TOLERANCE", "B_TOLERANCE", "FORCE_TOLERANCE", "LOAD_BEARING", "CellComparison",
           "RingValidation", "check_pressures", "ring_summary_text", "validate_cell",
           "validate_ring"]

#: The issue's targets: the cell's area change and each load-bearing contact's force.
AREA_TOLERANCE, FORCE_TOLERANCE = 0.10, 0.20
#: A contact bears load if its FEM force is at least this fraction of the largest.
LOAD_BEARING = 0.05
#: The FEM's coarse mesh (that of the tests): 27 thousand unknowns for 7 disks.
COARSE_MESH = {"contact_size_mm": 0.1, "size_mm": 2.0, "wall_size_mm": 1.0,
               "hinge_size_mm": 0.2}


def check_pressures(pressures_mpa) -> np.ndarray:
    """The ramp's pressures as an array, or raise unless there are some, all finite and
    > 0 MPa."""
    pressures = np.asarray(pressures_mpa, dtype=float).reshape(-1)
    if not len(pressures) or not np.all(np.isfinite(pressures)) or np.any(pressures <= 0):
        raise ParameterError(f"pressures must be finite numbers > 0 MPa, got "
                             f"{pressures.tolist()}; e.g. 0.01 0.02")
    return pressures


@dataclass(frozen=True, eq=False)
class CellComparison:
    """FEM and DEM of one cell along the same pressures (see :func:`validate_cell`)."""

    pressure_mpa: np.ndarray
    fem_inward_mm: np.ndarray
    dem_inward_mm: np.ndarray
    fem_area_change_mm2: np.ndarray
    dem_area_change_mm2: np.ndarray
    fem_forces_n: dict
    dem_forces_n: dict
    fem_seconds: float
    dem_seconds: float
    n_unknowns: int
    factorisations: np.ndarray
    hinge_at_neck: bool = False

    @property
    def contacts(self) -> list[str]:
        return sorted(set(self.fem_forces_n) | set(self.dem_forces_n))

    def force(self, which: str, key: str) -> np.ndarray:
        forces = self.fem_forces_n if which == "fem" else self.dem_forces_n
        return forces.get(key, np.zeros(len(self.pressure_mpa)))

    def load_bearing(self, step: int = -1) -> list[str]:
        """The contacts whose FEM force at ``step`` is at least :data:`LOAD_BEARING` of the
        largest there."""
        top = max((self.force("fem", k)[step] for k in self.contacts), default=0.0)
        return [k for k in self.contacts if top > 0 and self.force("fem", k)[step]
                >= LOAD_BEARING * top]

    def verdict(self, step: int = -1) -> dict:
        """The targets at ``step`` (default: the largest pressure): the area change's and
        every load-bearing force's relative error, DEM against FEM, and whether each is
        met."""
        fem_a, dem_a = self.fem_area_change_mm2[step], self.dem_area_change_mm2[step]
        area = abs(dem_a - fem_a) / abs(fem_a) if fem_a else math.inf
        errors = {k: abs(self.force("dem", k)[step] - self.force("fem", k)[step])
                  / self.force("fem", k)[step] for k in self.load_bearing(step)}
        worst = max(errors.values(), default=0.0)
        return {"pressure_mpa": float(self.pressure_mpa[step]), "area_error": float(area),
                "area_met": bool(area <= AREA_TOLERANCE), "force_errors": errors,
                "worst_force_error": float(worst),
                "forces_met": bool(errors) and worst <= FORCE_TOLERANCE}

    def rows(self) -> list[dict]:
        out = []
        for i, p in enumerate(self.pressure_mpa):
            row = {"pressure_mpa": float(p),
                   "fem_inward_displacement_mm": float(self.fem_inward_mm[i]),
                   "dem_inward_displacement_mm": float(self.dem_inward_mm[i]),
                   "fem_area_change_mm2": float(self.fem_area_change_mm2[i]),
                   "dem_area_change_mm2": float(self.dem_area_change_mm2[i])}
            for k in self.contacts:
                row[f"fem {k} N"] = float(self.force("fem", k)[i])
                row[f"dem {k} N"] = float(self.force("dem", k)[i])
            out.append(row)
        return out


def validate_cell(centres_mm, diameters_mm, pressures_mpa, out_dir=None, mesh=None,
                  progress: bool = False, hinge_at_neck: bool = False,
                  friction: float = 0.0, contact_law: str = "power") -> CellComparison:
    """The cell with disks at ``centres_mm`` (cell 0 of the default ring) under each of
    ``pressures_mpa`` in the FEM and in the DEM; with ``out_dir``, write the files of the
    module docstring there. ``mesh``: the FEM mesh's sizes (default
    :data:`COARSE_MESH`; ``{}`` for :class:`multiscale.fem.cell.CellSetup`'s defaults).
    ``hinge_at_neck``: the DEM's necks at their printed place
    (:func:`multiscale.ring.cell.one_cell`); default at the nodes, as in the ring.
    ``friction``: Coulomb's mu of every contact in both (the FEM's penalty friction,
    ``CellSetup(friction=mu)``; the DEM's tangential springs,
    :class:`multiscale.ring.friction.Friction` with mu_pp = mu_pw = mu and no substrate);
    default 0, frictionless. ``contact_law``: the DEM's FEM-calibrated contacts as the
    fitted power law (default) or the fitted linear springs
    (:class:`multiscale.ring.calibrated.StiffnessChoice`)."""
    import time

    from multiscale.fem.cell import CellSetup, build_cell, pressure_ramp
    from multiscale.ring.calibrated import StiffnessChoice
    from multiscale.ring.cell import one_cell
    from multiscale.ring.cell import pressure_ramp as dem_ramp
    from multiscale.ring.friction import Friction

    pressures = check_pressures(pressures_mpa)
    choice = StiffnessChoice(contact_law=contact_law)  # checks the law
    mesh = COARSE_MESH if mesh is None else mesh
    setup = CellSetup(centres_mm, diameters_mm, friction=friction, **mesh)  # checks mu
    mu = setup.friction
    start = time.perf_counter()
    cell = build_cell(setup,
                      mesh_dir=None if out_dir is None else Path(out_dir) / "mesh")
    fem = pressure_ramp(cell, pressures, progress=progress, keep_fields=out_dir is not None)
    fem_s = time.perf_counter() - start
    start = time.perf_counter()
    dem_friction = Friction(mu_pp=mu, mu_pw=mu, substrate_mu=0.0) if mu > 0 else None
    dem = dem_ramp(one_cell(centres_mm, diameters_mm, stiffness=choice,
                            hinge_at_neck=hinge_at_neck, friction=dem_friction), pressures)
    dem_s = time.perf_counter() - start
    result = CellComparison(pressures, fem.inward_displacement_mm, dem.inward_displacement_mm,
                            fem.cavity_area_mm2 - fem.reference_area_mm2, dem.area_change_mm2,
                            fem.contact_forces_n, dem.contact_forces_n, fem_s, dem_s,
                            fem.n_unknowns, fem.newton_iterations, hinge_at_neck)
    if out_dir is not None:
        _write(result, fem, Path(out_dir))
    return result


def _write(result: CellComparison, fem, out: Path) -> None:
    from multiscale.fem._output import _figure
    from multiscale.fem.cell import write_cell
    from multiscale.io.csv import write_csv_rows

    out.mkdir(parents=True, exist_ok=True)
    write_csv_rows(out / "comparison.csv", result.rows())
    write_cell(fem, out, stem="fem")
    p = result.pressure_mpa
    plt, fig, (left, right) = _figure()
    left.plot(p, result.fem_inward_mm, "o-", label="FEM")
    left.plot(p, result.dem_inward_mm, "s--", label="DEM")
    left.set(xlabel="P (MPa)", ylabel="outer wall's mean inward displacement (mm)")
    right.plot(p, result.fem_area_change_mm2, "o-", label="FEM")
    right.plot(p, result.dem_area_change_mm2, "s--", label="DEM")
    right.set(xlabel="P (MPa)", ylabel="cell's area change (mm²)")
    left.legend()
    fig.savefig(out / "curves.png", dpi=120)
    plt.close(fig)
    plt, fig, (ax,) = _figure(1)
    top = 0.0
    for i, pressure in enumerate(p):
        fem_f = np.array([result.force("fem", k)[i] for k in result.contacts])
        dem_f = np.array([result.force("dem", k)[i] for k in result.contacts])
        ax.plot(fem_f, dem_f, "o", label=f"P = {pressure:g} MPa")
        top = max(top, fem_f.max(initial=0.0), dem_f.max(initial=0.0))
    line = np.array([0.0, top * 1.05])
    ax.plot(line, line, "k-", lw=0.8, label="DEM = FEM")
    ax.fill_between(line, (1 - FORCE_TOLERANCE) * line, (1 + FORCE_TOLERANCE) * line,
                    color="0.9", label=f"± {FORCE_TOLERANCE:.0%}")
    ax.set(xlabel="contact force, FEM (N)", ylabel="contact force, DEM (N)")
    ax.legend()
    _finish(plt, fig, out / "forces.png", out / "summary.md", summary_text(result))


def _finish(plt, fig, figure, summary, text) -> None:
    """Save and close ``fig`` as ``figure`` and write ``text`` to ``summary`` (atomic)."""
    from multiscale.io._atomic import write_atomic

    fig.savefig(figure, dpi=120)
    plt.close(fig)
    write_atomic(summary, lambda fh: fh.write(text))


def summary_text(result: CellComparison) -> str:
    """``summary.md``: the run, the table at the largest pressure and the verdict."""
    v = result.verdict()
    lines = [
        "# One cell: the DEM against the FEM", "",
        f"FEM: {result.n_unknowns} unknowns, {result.fem_seconds:.1f} s, Newton iterations per "
        f"step {result.factorisations.tolist()}; DEM: {result.dem_seconds:.2f} s, hinges "
        f"{'at their printed necks' if result.hinge_at_neck else 'at the nodes'}.", "",
        f"At P = {v['pressure_mpa']:g} MPa:", "",
        "| quantity | FEM | DEM | DEM/FEM |", "|---|---|---|---|"]

    def row(name, a, b):
        ratio = f"{b / a:.3g}" if a else "-"
        lines.append(f"| {name} | {a:.4g} | {b:.4g} | {ratio} |")

    row("outer wall's mean inward displacement (mm)", result.fem_inward_mm[-1],
        result.dem_inward_mm[-1])
    row("area change (mm²)", result.fem_area_change_mm2[-1], result.dem_area_change_mm2[-1])
    for k in result.contacts:
        a, b = result.force("fem", k)[-1], result.force("dem", k)[-1]
        if max(a, b) > 0.0:
            row(f"{k} (N)", a, b)
    met = {True: "met", False: "NOT met"}
    lines += ["", "Verdict (targets: area change within "
              f"{AREA_TOLERANCE:.0%}, every load-bearing contact force within "
              f"{FORCE_TOLERANCE:.0%}; load-bearing: at least {LOAD_BEARING:.0%} of the "
              "largest FEM force):", "",
              f"- area change: {100 * v['area_error']:.0f} % off, {met[v['area_met']]};",
              f"- contact forces: worst {100 * v['worst_force_error']:.0f} % off over "
              f"{len(v['force_errors'])} load-bearing contacts, {met[v['forces_met']]}."]
    return "\n".join(lines) + "\n"


# ------------------------------------------------------------------------- the ring
#: The issue's target for the ring with one disk per cell: B within this, DEM against FEM.
B_TOLERANCE = 0.10


@dataclass(frozen=True, eq=False)
class RingValidation:
    """The ring with one disk per cell (or none) in the FEM and in the DEM with its hinges
    at the nodes and at their printed necks (see :func:`validate_ring`)."""

    diameter_mm: float
    load: str
    fem: object  # multiscale.fem.ring.RingCurve
    nodes: object  # RingComparison, the DEM's hinges at the nodes
    necks: object  # RingComparison, at their printed necks
    fem_seconds: float
    dem_seconds: float
    large_rotations: bool = False

    def within_range(self, comparison) -> tuple[float, float]:
        """The pressures ``(first, last)`` (MPa) of the longest run of loaded, unbuckled
        steps from the first loaded one over which ``comparison``'s B is within
        :data:`B_TOLERANCE` (nan, nan if the first step is not)."""
        ok = (comparison.unbuckled & (np.abs(comparison.ratio - 1.0) <= B_TOLERANCE))[1:]
        p = comparison.pressure_mpa[1:]
        if not len(ok) or not ok[0]:
            return math.nan, math.nan
        last = len(ok) if ok.all() else int(np.argmin(ok))
        return float(p[0]), float(p[last - 1])

    def rows(self) -> list[dict]:
        out = []
        for a, b in zip(self.nodes.rows(), self.necks.rows(), strict=True):
            row = {k: v for k, v in a.items() if k.startswith(("pressure", "fem"))}
            row.update({f"dem nodes {k[4:]}" if k.startswith("dem_") else f"nodes {k}": v
                        for k, v in a.items() if not k.startswith(("pressure", "fem"))})
            row.update({f"dem necks {k[4:]}" if k.startswith("dem_") else f"necks {k}": v
                        for k, v in b.items() if not k.startswith(("pressure", "fem"))})
            out.append(row)
        return out


def validate_ring(diameter_mm: float, pressures_mpa, load: str = "cord", out_dir=None,
                  progress: bool = False, large_rotations: bool = False) -> RingValidation:
    """The designed ring with one disk of ``diameter_mm`` per cell (0: empty) under a cord
    (``load="cord"``, tension T = P R h) or a pressure on its outer face, from rest
    through ``pressures_mpa``: the FEM's sector (:func:`multiscale.fem.ring.build_ring`,
    its default mesh) against the ring DEM with its hinges at the nodes and at their
    printed necks (:func:`multiscale.fem.ring.dem_ring_ramp`,
    :func:`multiscale.fem.ring.compare_ring`). With ``out_dir``: ``comparison.csv``,
    ``curves.png`` (area strain and B against P), ``fem.csv`` and ``fem.pvd`` (the
    FEM's curve and fields) and ``summary.md`` (the verdict: B within
    :data:`B_TOLERANCE` where no wall has buckled). ``large_rotations``: the FEM
    geometrically nonlinear (:attr:`multiscale.fem.ring.RingSetup.large_rotations`), as
    the DEM is, so that both see the ring's stability under the cord."""
    import time

    from multiscale.fem.ring import (
        RingSetup,
        build_ring,
        compare_ring,
        dem_ring_ramp,
        ring_pressure_ramp,
    )

    pressures = check_pressures(pressures_mpa)
    if load not in ("cord", "pressure"):
        raise ParameterError(f"load must be 'cord' or 'pressure', got {load!r}")
    start = time.perf_counter()
    fem = build_ring(RingSetup(diameter_mm=diameter_mm, large_rotations=large_rotations),
                     mesh_dir=None if out_dir is None else Path(out_dir) / "mesh")
    curve = ring_pressure_ramp(fem, pressures, progress=progress, load=load,
                               keep_fields=out_dir is not None)
    fem_s = time.perf_counter() - start
    start = time.perf_counter()
    comparisons = [compare_ring(curve, dem_ring_ramp(diameter_mm, pressures, load=load,
                                                     hinge_at_neck=neck),
                                tolerance=B_TOLERANCE) for neck in (False, True)]
    result = RingValidation(float(diameter_mm), load, curve, *comparisons, fem_s,
                            time.perf_counter() - start, bool(large_rotations))
    if out_dir is not None:
        _write_ring(result, Path(out_dir))
    return result


def _write_ring(result: RingValidation, out: Path) -> None:
    from multiscale.fem._output import _figure
    from multiscale.fem.ring import write_ring
    from multiscale.io.csv import write_csv_rows

    out.mkdir(parents=True, exist_ok=True)
    write_csv_rows(out / "comparison.csv", result.rows())
    write_ring(result.fem, out, stem="fem")
    p = result.nodes.pressure_mpa
    plt, fig, (left, right) = _figure()
    left.plot(p, result.nodes.fem_strain, "o-", label="FEM")
    right.plot(p, result.nodes.fem_b_mpa, "o-", label="FEM")
    for name, c, style in (("DEM, hinges at the nodes", result.nodes, "s--"),
                           ("DEM, hinges at the necks", result.necks, "^:")):
        left.plot(p, c.dem_strain, style, label=name)
        right.plot(p, c.dem_b_mpa, style, label=name)
    left.set(xlabel="P (MPa)", ylabel="cavity's area strain")
    right.set(xlabel="P (MPa)", ylabel="B (MPa)")
    left.legend()
    _finish(plt, fig, out / "curves.png", out / "summary.md", ring_summary_text(result))


def ring_summary_text(result: RingValidation) -> str:
    """``summary.md`` of :func:`validate_ring`: B along the ramp and the verdict."""
    fill = f"one {result.diameter_mm:g} mm disk per cell" if result.diameter_mm else "empty"
    law = ("large rotations (neo-Hookean)" if result.large_rotations
           else "linear elasticity")
    lines = [f"# The ring ({fill}, {result.load}): the DEM against the FEM", "",
             f"FEM (the sector, {law}): {result.fem.n_unknowns} unknowns, "
             f"{result.fem_seconds:.1f} s; the two DEM ramps {result.dem_seconds:.1f} s.", "",
             "| P (MPa) | B FEM (MPa) | B DEM, nodes | DEM/FEM | B DEM, necks | DEM/FEM |",
             "|---|---|---|---|---|---|"]
    a, b = result.nodes, result.necks
    fem_b = result.fem.bulk_modulus()  # over every step (each ratio: its own unbuckled ones)
    for i, p in enumerate(a.pressure_mpa):
        if p > 0.0:
            lines.append(f"| {p:.4g} | {fem_b[i]:.4g} | {a.dem_b_mpa[i]:.4g} | "
                         f"{a.ratio[i]:.3g} | {b.dem_b_mpa[i]:.4g} | {b.ratio[i]:.3g} |")
    lines += ["", f"Verdict (target: B within {B_TOLERANCE:.0%} where no wall has buckled; nan: "
              "after a buckle, the ring's 16-fold symmetry broken):", ""]
    for name, c in (("hinges at the nodes", a), ("hinges at the necks", b)):
        first, last = result.within_range(c)
        where = (f"within from {first:g} to {last:g} MPa" if np.isfinite(first)
                 else "not within at the first pressure")
        lines.append(f"- {name}: worst {100 * c.worst:.0f} % off, {where}"
                     f"{'; met' if c.within else '; NOT met over the whole ramp'}.")
    return "\n".join(lines) + "\n"


# ------------------------------------------------------------------ the cell in shear
@dataclass(frozen=True, eq=False)
class ShearComparison:
    """FEM and DEM of one cell along the same shear path (see :func:`validate_shear`)."""

    pressure_mpa: np.ndarray
    shear_mm: np.ndarray
    fem_force_n: np.ndarray
    dem_force_n: np.ndarray
    fem_area_change_mm2: np.ndarray
    dem_area_change_mm2: np.ndarray
    estimate_n_per_mm: float
    hinge_at_neck: bool = False

    def stiffness(self, which: str) -> float:
        """The shear's tangent stiffness over the sheared steps (a least-squares line of
        force against shear at the held pressure), N/mm."""
        force = self.fem_force_n if which == "fem" else self.dem_force_n
        on = self.shear_mm != 0.0
        return float(np.polyfit(self.shear_mm[on], force[on], 1)[0])

    def rows(self) -> list[dict]:
        return [{"pressure_mpa": float(p), "shear_mm": float(s), "fem_shear_force_N": float(a),
                 "dem_shear_force_N": float(b), "fem_area_change_mm2": float(c),
                 "dem_area_change_mm2": float(d)}
                for p, s, a, b, c, d in zip(self.pressure_mpa, self.shear_mm, self.fem_force_n,
                                            self.dem_force_n, self.fem_area_change_mm2,
                                            self.dem_area_change_mm2, strict=True)]


def shear_estimate(ring=None, stiffness=None) -> float:
    r"""The cell's shear stiffness by hand, N/mm: the outer hubs moved by s along the
    tangent, the inner hubs held. The two radial walls (length L, at
    :math:`\pm\pi/n` to the axis) are tilted by :math:`s\cos(\pi/n)/L` and stretched
    (one) and shortened (the other) by :math:`s\sin(\pi/n)`: axially each is a spring of
    :math:`1/(L/(E t h) + 2 c_{neck})` (the necks' axial compliance), in bending a
    fixed-guided beam of :math:`12 EI/L^3`,

    .. math:: k = 2\,[k_{ax}\sin^2(\pi/n) + (12EI/L^3)\cos^2(\pi/n)].

    The disks add nothing (the packing is not sheared by this motion: the empty DEM cell
    has the same stiffness)."""
    from multiscale.geometry import Ring
    from multiscale.ring.calibrated import StiffnessChoice

    ring = Ring() if ring is None else ring
    st = StiffnessChoice().resolve(ring, np.zeros(0)) if stiffness is None else stiffness
    t, h = float(ring.wall_thickness), float(ring.height)
    loop = ring.cell_nodes[0]
    length = float(np.linalg.norm(ring.nodes[loop[1]] - ring.nodes[loop[0]]))
    e = st.wall_youngs_modulus_mpa
    axial = 1.0 / (length / (e * t * h) + 2.0 * (st.neck_compliance_mm_per_n or 0.0))
    bending = 12.0 * e * h * t ** 3 / 12.0 / length ** 3
    a = math.pi / ring.n_cells
    return 2.0 * (axial * math.sin(a) ** 2 + bending * math.cos(a) ** 2)


def validate_shear(centres_mm, diameters_mm, shears_mm, pressure_mpa: float = 0.01,
                   mesh=None, hinge_at_neck: bool = False) -> ShearComparison:
    """The cell of :func:`validate_cell` in shear: the outer wall's end hubs moved along
    the tangent by ``shears_mm`` at ``pressure_mpa`` (ramped up first, in 4 steps), the
    inner wall's held, in the FEM (:func:`multiscale.fem.cell.shear_ramp`) and the DEM
    (:func:`multiscale.ring.cell.shear_ramp`), with the hand estimate
    (:func:`shear_estimate`)."""
    from multiscale.fem.cell import CellSetup, build_cell
    from multiscale.fem.cell import shear_ramp as fem_shear
    from multiscale.ring.cell import one_cell
    from multiscale.ring.cell import shear_ramp as dem_shear

    mesh = COARSE_MESH if mesh is None else mesh
    fem = fem_shear(build_cell(CellSetup(centres_mm, diameters_mm, **mesh)), shears_mm,
                    pressure_mpa=pressure_mpa, keep_fields=False)
    cell = one_cell(centres_mm, diameters_mm, hinge_at_neck=hinge_at_neck)
    dem = dem_shear(cell, shears_mm, pressure_mpa=pressure_mpa)
    return ShearComparison(fem.pressure_mpa, fem.shear_mm, fem.shear_force_n,
                           dem.shear_force_n, fem.cavity_area_mm2 - fem.reference_area_mm2,
                           dem.area_change_mm2, shear_estimate(stiffness=cell.model.stiffness),
                           hinge_at_neck)


def write_shear(result: ShearComparison, out_dir) -> str:
    """``shear.csv`` and ``shear.png`` (the force against the shear, FEM and DEM, and the
    hand estimate's line) in ``out_dir``; returns the summary's lines (markdown)."""
    from multiscale.fem._output import _figure
    from multiscale.io.csv import write_csv_rows

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    write_csv_rows(out / "shear.csv", result.rows())
    on = result.shear_mm != 0.0
    plt, fig, (ax,) = _figure(1)
    ax.plot(result.shear_mm[on], result.fem_force_n[on], "o-", label="FEM")
    ax.plot(result.shear_mm[on], result.dem_force_n[on], "s--", label="DEM")
    s = result.shear_mm[on]
    ax.plot(s, result.fem_force_n[on][0] + result.estimate_n_per_mm * (s - s[0]), "k:",
            label="hand estimate's slope")
    ax.set(xlabel="shear of the outer hubs (mm)", ylabel="shear force (N)")
    ax.legend()
    fig.savefig(out / "shear.png", dpi=120)
    plt.close(fig)
    k_fem, k_dem = result.stiffness("fem"), result.stiffness("dem")
    return "\n".join([
        "", f"## Shear at P = {result.pressure_mpa[-1]:g} MPa", "",
        "| | FEM | DEM | DEM/FEM | hand estimate |", "|---|---|---|---|---|",
        f"| shear stiffness (N/mm) | {k_fem:.4g} | {k_dem:.4g} | {k_dem / k_fem:.3g} | "
        f"{result.estimate_n_per_mm:.4g} (the radial walls' stretch and bending) |", ""])
