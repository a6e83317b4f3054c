r"""The ring DEM restricted to one cell: the DEM side of the cell FEM (issue 14).

:func:`one_cell` builds the ring model (:class:`multiscale.ring.model.RingModel`: beams,
hub hinges, wall contact, FEM-calibrated stiffnesses, frictionless) of the designed
ring with disks in cell 0 only, and holds it as the cell FEM
(:mod:`multiscale.fem.cell`) is held:

- every wall node outside cell 0's walls is fixed, and so are cell 0's four corner
  hubs (the ring nodes it shares with its neighbours); its walls' interior nodes and
  the outer wall's two middle hubs are free;
- a corner hub does not turn (the FEM clamps it): each of cell 0's walls that ends
  there turns through its own neck against the fixed hub,
  :math:`\tfrac12 k_\theta \psi_i^2`. In the ring a hub turns freely, and a hub of m
  walls is one spring of :math:`k_\theta/m` per pair of walls
  (:func:`multiscale.ring.structure._hub_hinges`); here the pair spring between two of
  cell 0's walls is removed and the pair spring between a cell 0 wall and a fixed
  wall of the neighbour (whose direction is the fixed hub's) is given one neck's
  :math:`k_\theta`. The outer wall's middle hubs keep the ring's two necks in series.

:func:`pressure_ramp` loads the outer wall with a pressure (on the wall's centre line;
the FEM's is on its outer face, 1 mm further out: the resultant differs by
``t / (2 R)``, 0.9 % on the 114 mm outer radius) and records what the FEM records: the
outer wall's mean inward displacement (the area it sweeps over its length), the cell's
area change (its centre-line polygon) and every contact's force, named as the FEM names
them (``"disk j-disk k"``, ``"disk j-wall w"`` with w the edge of the cell's loop).
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace
from functools import cached_property

import numpy as np

from multiscale._validate import disk_arrays
from multiscale.errors import ParameterError
from multiscale.geometry import Ring
from multiscale.geometry.polygon import polygon_area
from multiscale.ring.loads import KernelLoad
from multiscale.ring.model import RingModel
from multiscale.ring.relax import FORCE_TOLERANCE_N
from multiscale.ring.stiffness import Stiffness
from multiscale.ring.structure import DEFAULT_SEGMENT_MM, AsBuilt

__all__ = ["CellResponse", "CellShear", "OneCell", "one_cell", "pressure_ramp", "shear_ramp"]

#: The cell of the ring that is free (the FEM's cell 0).
CELL = 0


@dataclass(frozen=True, eq=False)
class _CellRingModel(RingModel):
    """A ring model whose hinge joints ``zero_joints`` are removed and ``neck_joints``
    given one neck's full stiffness (the clamped corner hubs of :func:`one_cell`)."""

    zero_joints: tuple = ()
    neck_joints: tuple = ()
    #: Nodes whose bonds and joints among themselves alone are removed (the fixed nodes:
    #: those elements carry no load of the cell, but would resist a grip that moves some
    #: of them; :func:`shear_ramp`'s reaction).
    idle_nodes: tuple = ()

    @cached_property
    def _arrays(self) -> dict:
        arrays = dict(RingModel._arrays.func(self))
        k = arrays["k_joint"].copy()
        k[list(self.zero_joints)] = 0.0
        k[list(self.neck_joints)] = self.stiffness.k_theta_nmm_per_rad
        if self.idle_nodes:
            idle = np.zeros(self.structure.n_nodes, dtype=bool)
            idle[list(self.idle_nodes)] = True
            k[np.all(idle[arrays["joints"]], axis=1)] = 0.0
            k_bond = arrays["k_bond"].copy()
            k_bond[np.all(idle[arrays["bonds"]], axis=1)] = 0.0
            arrays["k_bond"] = np.ascontiguousarray(k_bond)
        arrays["k_joint"] = np.ascontiguousarray(k)
        return arrays


@dataclass(frozen=True, eq=False)
class OneCell:
    """Cell 0 of the ring in the DEM, held as in the cell FEM; make with :func:`one_cell`.

    Attributes
    ----------
    model : RingModel
        The ring with the disks of cell 0 and the corner hubs clamped.
    fixed_nodes : (M,) int array
        The wall nodes that do not move.
    corner_nodes : tuple of int
        Cell 0's corner hubs (ring nodes).
    outer_chain : (K,) int array
        The outer wall's nodes from corner to corner.
    """

    model: RingModel
    fixed_nodes: np.ndarray
    corner_nodes: tuple
    outer_chain: np.ndarray

    @property
    def ring(self) -> Ring:
        return self.model.ring

    def load(self, pressure_mpa: float) -> KernelLoad:
        """The kernel load of a pressure on the outer wall, with the nodes held."""
        if not np.isfinite(pressure_mpa) or pressure_mpa < 0:
            raise ParameterError(f"pressure_mpa must be a finite number >= 0, got "
                                 f"{pressure_mpa!r}")
        return KernelLoad(p_h=float(pressure_mpa) * self.model.height_mm,
                          fixed=self.fixed_nodes)

    def area(self, x) -> float:
        """The area enclosed by cell 0's wall centre lines at ``x``, mm²."""
        loop = self.model.structure.cell_loops[CELL]
        return float(polygon_area(np.asarray(x)[loop]))

    def inward_displacement(self, x) -> float:
        """The outer wall's mean inward displacement from rest: the area between its rest
        and current centre lines over its rest length, mm (> 0 inward)."""
        chain = self.outer_chain
        rest = self.model.structure.rest_nodes_mm[chain]
        now = np.asarray(x)[chain]
        # the outer wall runs counter-clockwise about the ring's centre: the polygon of
        # its rest line and its current line reversed is counter-clockwise (> 0) when
        # the wall has moved inward
        swept = polygon_area(np.vstack([rest, now[::-1]]))
        length = float(np.sum(np.hypot(*np.diff(rest, axis=0).T)))
        return swept / length

    def contact_forces(self, x) -> dict[str, float]:
        """Every contact's force at ``x``, N: ``"disk j-disk k"`` (j < k) and
        ``"disk j-wall w"`` (w the edge of cell 0's loop, the disk's forces on all the
        segments of that wall summed)."""
        c = self.model.contacts(x)
        edge = {bond: w for w, bond in enumerate(self.ring.cell_bonds[CELL])}
        out: dict[str, float] = {}
        for (j, k), f in zip(c["pp"], c["pp_force"], strict=True):
            j, k = sorted((int(j), int(k)))
            out[f"disk {j}-disk {k}"] = out.get(f"disk {j}-disk {k}", 0.0) + float(f)
        for (j, _), wall, f in zip(c["pw"], c["pw_wall"], c["pw_force"], strict=True):
            key = f"disk {int(j)}-wall {edge[int(wall)]}"
            out[key] = out.get(key, 0.0) + float(f)
        return out


def one_cell(centres_mm, diameters_mm, ring: Ring | None = None, stiffness=None,
             segment_length_mm: float = DEFAULT_SEGMENT_MM,
             hinge_at_neck: bool = False, friction=None) -> OneCell:
    """Cell 0 of the designed ring with disks at ``centres_mm`` (the ring's frame), in
    the DEM, held as in the cell FEM (module docstring).

    ``hinge_at_neck``: the necks at their printed place on rigid hubs
    (:attr:`multiscale.ring.structure.AsBuilt.hinge_at_neck`); a clamped corner hub is
    then its node held with its neighbours' stubs, which hold cell 0's stubs through the
    rigid hub, and each of cell 0's walls turns at its own neck.

    ``stiffness``: a :class:`multiscale.ring.stiffness.Stiffness` or a choice resolved
    for these disks (default: the FEM calibration, as the ring's). The ring is the
    designed one (no imperfection, no clearance: the FEM's disks are given as they are).
    ``friction``: a :class:`multiscale.ring.friction.Friction` (default none, as the
    frictionless cell FEM); to compare with ``CellSetup(friction=mu)``, give the contacts'
    mu and no substrate (the FEM has no print bed).
    """
    from multiscale.ring.calibrated import StiffnessChoice

    ring = Ring() if ring is None else ring
    centres, diameters = disk_arrays(centres_mm, diameters_mm)
    stiffness = StiffnessChoice() if stiffness is None else stiffness
    if not isinstance(stiffness, Stiffness):
        stiffness = stiffness.resolve(ring, diameters)
    as_built = AsBuilt(segment_length_mm=segment_length_mm, imperfection_mm=0.0,
                       disk_clearance_mm=0.0, hinge_at_neck=hinge_at_neck)
    base = RingModel.build(ring, "empty", stiffness, as_built=as_built, friction=friction)
    walls = base.structure
    cell_bonds = set(ring.cell_bonds[CELL])
    loop = ring.cell_nodes[CELL]
    shared = set()
    for k, other in enumerate(ring.cell_nodes):
        if k != CELL:
            shared |= set(loop) & set(other)
    corners = tuple(sorted(int(n) for n in shared))
    free = set()
    for w in cell_bonds:
        free |= {int(n) for n in walls.wall_nodes[w]}
    free -= set(corners)
    fixed = np.array(sorted(set(range(walls.n_nodes)) - free), dtype=np.int64)
    # the wall of each hinge end: the node next to the hub on wall w
    end_wall = {}
    for w, (a, b) in enumerate(np.asarray(ring.bonds)):
        end_wall[(int(a), int(walls.wall_nodes[w][1]))] = w
        end_wall[(int(b), int(walls.wall_nodes[w][-2]))] = w
    zero, neck = [], []
    for row, (node, e1, e2) in enumerate(walls.joints[: walls.n_hinges]):
        if int(node) not in corners:
            continue
        inside = [end_wall[(int(node), int(e))] in cell_bonds for e in (e1, e2)]
        if all(inside):
            zero.append(row)
        elif any(inside):
            neck.append(row)
    values = {f.name: getattr(base, f.name) for f in fields(RingModel)}
    values.update(radii_mm=diameters / 2.0, disk_cells=np.full(len(diameters), CELL),
                  disk_positions_mm=centres)
    model = _CellRingModel(**values, zero_joints=tuple(zero), neck_joints=tuple(neck))
    m = ring.outer_segments
    chain = [int(n) for i in range(1, m + 1)
             for n in walls._wall_between(loop[i], loop[i + 1])[:-1]] + [int(loop[m + 1])]
    return OneCell(model, fixed, corners, np.array(chain, dtype=np.int64))


@dataclass(frozen=True)
class CellResponse:
    """The DEM cell's response along a pressure ramp, one entry per load step."""

    pressure_mpa: np.ndarray
    inward_displacement_mm: np.ndarray
    area_change_mm2: np.ndarray
    contact_forces_n: dict
    fire_steps: np.ndarray
    states: np.ndarray


def pressure_ramp(cell: OneCell, pressures_mpa,
                  force_tolerance_n: float = FORCE_TOLERANCE_N) -> CellResponse:
    """Relax ``cell`` under each pressure in turn, from the state before (the first from
    the disks' given centres; with friction, its history carried from step to step)."""
    pressures = np.asarray(pressures_mpa, dtype=float).reshape(-1)
    model = cell.model
    x = model.initial_state()
    a0 = cell.area(x)
    history = model.friction_history(x)  # None without friction
    rows, states = [], []
    for p in pressures:
        res = model.relax(x, cell.load(float(p)), force_tolerance_n,
                          where=f"one cell, P = {p:g} MPa", history=history)
        x, history = res.x, res.history
        states.append(x)
        rows.append((cell.inward_displacement(x), cell.area(x) - a0,
                     cell.contact_forces(x), res.n_steps))
    keys = sorted({k for r in rows for k in r[2]})
    forces = {k: np.array([r[2].get(k, 0.0) for r in rows]) for k in keys}
    return CellResponse(pressures, np.array([r[0] for r in rows]),
                        np.array([r[1] for r in rows]), forces,
                        np.array([r[3] for r in rows]), np.array(states))


@dataclass(frozen=True)
class CellShear:
    """The DEM cell's response along a shear path (the FEM's
    :func:`multiscale.fem.cell.shear_ramp`), one entry per load step."""

    pressure_mpa: np.ndarray
    shear_mm: np.ndarray
    shear_force_n: np.ndarray
    inward_displacement_mm: np.ndarray
    area_change_mm2: np.ndarray
    contact_forces_n: dict
    fire_steps: np.ndarray


def shear_ramp(cell: OneCell, shears_mm, pressure_mpa: float = 0.0, preload_steps: int = 4,
               force_tolerance_n: float = FORCE_TOLERANCE_N) -> CellShear:
    """The outer wall's end hubs moved by each of ``shears_mm`` along the cell's tangent
    (perpendicular to its axis, counter-clockwise), the inner wall's end hubs held, as
    the cell FEM's :func:`multiscale.fem.cell.shear_ramp` (with ``pressure_mpa`` > 0
    first ramped up in ``preload_steps`` steps, shear 0, and held; those steps are part
    of the curve).

    A hub moves rigidly: its node and the fixed walls' nodes next to it (which set its
    turn: the neighbours' stubs with the necks, their first segment's end without)
    translate together. The shear force is the grips' force along the tangent on the
    outer hubs, from the cell's own bonds, hinges and contacts (the fixed walls outside
    the cell, which the FEM does not have, left out).
    """
    shears = np.asarray(shears_mm, dtype=float).reshape(-1)
    if not len(shears) or not np.all(np.isfinite(shears)):
        raise ParameterError(f"shears_mm must be finite numbers (mm), got {shears.tolist()}")
    pressure = float(pressure_mpa)
    if not np.isfinite(pressure) or pressure < 0.0:
        raise ParameterError(f"pressure_mpa must be a finite number >= 0, got {pressure_mpa!r}")
    pressures = np.zeros(len(shears))
    if pressure > 0.0:
        pre = np.linspace(pressure / preload_steps, pressure, int(preload_steps))
        pressures = np.concatenate([pre, np.full(len(shears), pressure)])
        shears = np.concatenate([np.zeros(len(pre)), shears])
    model, ring = cell.model, cell.ring
    loop = ring.cell_nodes[CELL]
    hubs = {int(loop[1]), int(loop[-2])}
    fixed = set(int(n) for n in cell.fixed_nodes)
    bonds = np.asarray(model.structure.bonds)
    moved = set(hubs)
    for a, b in bonds:
        if int(a) in hubs and int(b) in fixed:
            moved.add(int(b))
        if int(b) in hubs and int(a) in fixed:
            moved.add(int(a))
    moved = np.array(sorted(moved), dtype=np.int64)
    angle = np.pi / ring.n_cells
    tangent = np.array([-np.sin(angle), np.cos(angle)])
    # the reaction from the cell's own elements: those among fixed nodes alone left out
    gauge = replace(model, idle_nodes=tuple(sorted(fixed)))
    x = model.initial_state()
    rest = x[moved].copy()
    a0 = cell.area(x)
    history = model.friction_history(x)
    rows = []
    for p, u in zip(pressures, shears, strict=True):
        x = x.copy()
        x[moved] = rest + u * tangent
        start = history
        res = model.relax(x, cell.load(float(p)), force_tolerance_n,
                          where=f"one cell, shear {u:g} mm at P = {p:g} MPa", history=start)
        x, history = res.x, res.history
        f = gauge.energy_and_forces(x, KernelLoad(p_h=float(p) * model.height_mm),
                                    history=start)[2]
        rows.append((-float(tangent @ f[moved].sum(axis=0)), cell.inward_displacement(x),
                     cell.area(x) - a0, cell.contact_forces(x), res.n_steps))
    keys = sorted({k for r in rows for k in r[3]})
    return CellShear(pressures, shears, np.array([r[0] for r in rows]),
                     np.array([r[1] for r in rows]), np.array([r[2] for r in rows]),
                     {k: np.array([r[3].get(k, 0.0) for r in rows]) for k in keys},
                     np.array([r[4] for r in rows]))
