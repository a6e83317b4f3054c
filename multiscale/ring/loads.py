r"""Loads on the ring (DESIGN.md section 3, "Loads").

Every load is a potential added to the ring's energy:

- hydrostatic pressure :math:`P` on the outer wall: :math:`+P h A_{out}`
  (:math:`A_{out}` the area inside the outer wall's centre-line);
- a cord of tension :math:`T` around the convex hull of the outer nodes:
  :math:`+T \times` the hull's perimeter; it presses only where it touches and
  its equivalent pressure is :math:`P = T f/(R h)` (Pashine et al. 2023), with
  :math:`f` the fraction of the outer wall it touches;
- shear (:class:`ShearSetup`): the nodes of the bottom cell's straight outer wall
  element (its middle outer wall) are clamped; the opposite cell's straight outer
  element is driven along its initial tangent :math:`d`. Under displacement control
  (the default) its nodes' coordinate along :math:`d` is imposed (:math:`u`, the same
  for all of them) and the rest is free: a grip that slides; the reaction is the force
  the grip applies along :math:`d`. Under force control a dead force :math:`F`
  (shared equally by the element's nodes) acts along :math:`d`, potential
  :math:`-F\cdot u`.

A :class:`Load` is one load state; :func:`bulk_loads` and :func:`shear_loads` make
the load paths that :func:`multiscale.ring.ramp.quasi_static` applies;
:func:`kernel_load` turns a load into the arrays the compiled kernels read
(:class:`KernelLoad`).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field, fields
from typing import TYPE_CHECKING

import numpy as np

from multiscale._validate import finite_number, integer_at_least
from multiscale.errors import ParameterError

if TYPE_CHECKING:
    from multiscale.ring.model import RingModel

__all__ = ["NO_LOAD", "SHEAR_CONTROLS", "KernelLoad", "Load", "ShearSetup", "bulk_loads",
           "grip_forces", "kernel_load", "shear_loads"]

#: Names that moved to :mod:`multiscale.ring.ramp`, still importable from here.
_RAMP_NAMES = ("CONTACT_THRESHOLD_N", "Ramp", "StepRecord", "quasi_static")


@dataclass(frozen=True)
class Load:
    """One load state: pressure (MPa), cord tension (N), shear force (N, force control)
    or imposed shear displacement (mm, displacement control)."""

    pressure_mpa: float = 0.0
    cord_tension_n: float = 0.0
    shear_force_n: float = 0.0
    shear_displacement_mm: float = 0.0

    def __post_init__(self):
        for f in fields(self):
            object.__setattr__(self, f.name, finite_number(f.name, getattr(self, f.name)))
        for name, unit in (("pressure_mpa", "MPa"), ("cord_tension_n", "N")):
            if getattr(self, name) < 0:
                raise ParameterError(f"{name} must be >= 0 {unit} (it pushes on the ring), "
                                     f"got {getattr(self, name)!r}")

    def describe(self) -> str:
        parts = []
        if self.pressure_mpa:
            parts.append(f"P = {self.pressure_mpa:.4g} MPa")
        if self.cord_tension_n:
            parts.append(f"T = {self.cord_tension_n:.4g} N")
        if self.shear_force_n:
            parts.append(f"F = {self.shear_force_n:.4g} N")
        if self.shear_displacement_mm:
            parts.append(f"u = {self.shear_displacement_mm:.4g} mm")
        return ", ".join(parts) or "no load"


#: How the shear is driven.
SHEAR_CONTROLS = ("displacement", "force")


@dataclass(frozen=True, eq=False)
class ShearSetup:
    """Where and how the shear acts.

    Attributes
    ----------
    fixed_cell, loaded_cell : int
        The clamped (bottom) cell and the driven (top, opposite) cell.
    fixed_nodes, loaded_nodes : tuple of int
        The nodes of their straight outer wall elements.
    direction : (2,) tuple
        Unit tangent of the driven element at the start (counter-clockwise).
    reference : tuple of (2,) tuples
        The driven nodes at the start, mm.
    axis : (2,) tuple
        Unit vector from the clamped element's centre to the driven one's.
    control : str
        ``"displacement"`` (a sliding grip imposes u) or ``"force"`` (a dead force F).
    """

    fixed_cell: int
    loaded_cell: int
    fixed_nodes: tuple
    loaded_nodes: tuple
    direction: tuple
    reference: tuple
    axis: tuple = (0.0, 1.0)
    control: str = "displacement"

    @classmethod
    def at(cls, model: RingModel, x, fixed_cell: int = 0,
           control: str = "displacement") -> ShearSetup:
        """The shear set-up of ``model`` in state ``x``: cell ``fixed_cell`` at the bottom."""
        ring = model.ring
        if ring.n_cells % 2:
            raise ParameterError(f"shear needs an even number of cells (a cell opposite the "
                                 f"fixed one), got n_cells = {ring.n_cells}")
        if control not in SHEAR_CONTROLS:
            raise ParameterError(f"shear control {control!r} is not one of "
                                 f"{', '.join(SHEAR_CONTROLS)}")
        loaded_cell = (fixed_cell + ring.n_cells // 2) % ring.n_cells
        walls = model.structure.wall_nodes
        fixed = tuple(int(i) for i in walls[ring.middle_outer_bond(fixed_cell)])
        loaded = tuple(int(i) for i in walls[ring.middle_outer_bond(loaded_cell)])
        x = np.asarray(x)
        d = x[loaded[-1]] - x[loaded[0]]
        d = d / np.linalg.norm(d)
        axis = x[list(loaded)].mean(axis=0) - x[list(fixed)].mean(axis=0)
        axis = axis / np.linalg.norm(axis)
        return cls(fixed_cell, loaded_cell, fixed, loaded, tuple(d.tolist()),
                   tuple(map(tuple, x[list(loaded)].tolist())), tuple(axis.tolist()), control)

    def displacement(self, x) -> float:
        """Mean displacement of the driven nodes along the direction, mm."""
        x = np.asarray(x)[list(self.loaded_nodes)]
        return float(np.mean((x - np.array(self.reference)) @ np.array(self.direction)))

    def impose(self, x, displacement_mm: float) -> np.ndarray:
        """``x`` with every driven node's coordinate along the direction set to
        ``displacement_mm`` from its reference (the other coordinates kept)."""
        x = np.array(x, dtype=float)
        idx = list(self.loaded_nodes)
        d = np.array(self.direction)
        now = (x[idx] - np.array(self.reference)) @ d
        x[idx] += np.outer(displacement_mm - now, d)
        return x

    def strain_direction(self) -> np.ndarray:
        """The unit deviatoric direction of the imposed shear, (2, 2): the symmetric part
        of ``direction (x) axis`` (a positive displacement gives a positive strain)."""
        d, n = np.array(self.direction), np.array(self.axis)
        m = 0.5 * (np.outer(d, n) + np.outer(n, d))
        m -= 0.5 * np.trace(m) * np.eye(2)
        return m / np.linalg.norm(m)

    def to_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict) -> ShearSetup:
        return cls(int(data["fixed_cell"]), int(data["loaded_cell"]),
                   tuple(data["fixed_nodes"]), tuple(data["loaded_nodes"]),
                   tuple(data["direction"]), tuple(map(tuple, data["reference"])),
                   tuple(data.get("axis", (0.0, 1.0))), str(data.get("control", "force")))


@dataclass(frozen=True, eq=False)
class KernelLoad:
    """A load as the arrays the compiled kernels read (made by :func:`kernel_load`).

    Attributes
    ----------
    p_h : float
        Pressure times the ring's height, N/mm.
    tension : float
        Cord tension, N.
    nodes : (L,) int array
        Nodes under a dead force.
    forces : (L, 2) array
        Those forces, N.
    reference : (L, 2) array
        Positions from which the dead forces' displacement is counted, mm.
    fixed : (M,) int array
        Nodes that do not move.
    slide_nodes : (L,) int array
        Nodes that cannot move along ``slide_dirs`` (a displacement-driven grip).
    slide_dirs : (L, 2) array
        Unit vectors.
    """

    p_h: float = 0.0
    tension: float = 0.0
    nodes: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    forces: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    reference: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    fixed: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    slide_nodes: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    slide_dirs: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))


#: The kernel arrays of no load (the default of the energy, relaxation and Hessian).
NO_LOAD = KernelLoad()


def kernel_load(model: RingModel, load: Load, shear: ShearSetup | None = None) -> KernelLoad:
    """The arrays of ``load`` for the compiled kernels."""
    p_h = load.pressure_mpa * model.height_mm
    if shear is None:
        if load.shear_force_n or load.shear_displacement_mm:
            raise ParameterError("a shear load needs a ShearSetup (clamped and driven nodes)")
        return KernelLoad(p_h=p_h, tension=load.cord_tension_n)
    fixed = np.array(shear.fixed_nodes, dtype=np.int64)
    loaded = np.array(shear.loaded_nodes, dtype=np.int64)
    d = np.array(shear.direction)
    if shear.control == "displacement":
        if load.shear_force_n:
            raise ParameterError("a displacement-controlled shear takes shear_displacement_mm, "
                                 f"not a force (got {load.shear_force_n:g} N)")
        return KernelLoad(p_h=p_h, tension=load.cord_tension_n, fixed=fixed,
                          slide_nodes=loaded, slide_dirs=np.tile(d, (len(loaded), 1)))
    if load.shear_displacement_mm:
        raise ParameterError("a force-controlled shear takes shear_force_n, not a displacement")
    forces = np.tile(load.shear_force_n / len(loaded) * d, (len(loaded), 1))
    return KernelLoad(p_h=p_h, tension=load.cord_tension_n, nodes=loaded, forces=forces,
                      reference=np.array(shear.reference, dtype=float), fixed=fixed)


def grip_forces(model: RingModel, x, load: Load, shear: ShearSetup, contacts=None,
                history=None) -> tuple[float, np.ndarray]:
    """``(reaction, clamp)``: the force the driven grip applies along the direction (N) and
    the force vector the clamp applies (N), at ``x`` under ``load``.

    Both are minus the ring's internal forces and the cord's or pressure's on those
    nodes (equilibrium of each node, the grip's own dead force left out). The cord and
    a pressure are self-balanced, so with no other support
    ``reaction + clamp . direction = 0`` (the test of the set-up; with the substrate's
    drag, minus the drag). With friction, ``history`` is the step's start.
    """
    kl = KernelLoad(p_h=load.pressure_mpa * model.height_mm, tension=load.cord_tension_n)
    f = model.energy_and_forces(x, kl, contacts, history)[2]
    d = np.array(shear.direction)
    reaction = -float(np.sum(f[list(shear.loaded_nodes)] @ d))
    clamp = -np.sum(f[list(shear.fixed_nodes)], axis=0)
    return reaction, clamp


def bulk_loads(maximum: float, n_steps: int, unload: bool = True, kind: str = "pressure",
               start: float = 0.0, through=()) -> list[Load]:
    """A ramp ``start -> maximum`` in ``n_steps`` equal steps, and back if ``unload``.

    ``kind``: ``"pressure"`` (MPa) or ``"cord"`` (tension, N). ``through``: values (same
    unit) the loading branch must pass through exactly, added to the equal steps (and to
    the unloading branch, mirrored).
    """
    n_steps = integer_at_least("n_steps", n_steps, 1)
    values = np.linspace(start, maximum, n_steps + 1)
    extra = [v for v in through if start < v < maximum
             and np.min(np.abs(values - v)) > 1e-12 * abs(maximum)]
    if extra:
        values = np.unique(np.concatenate([values, extra]))
    if unload:
        values = np.concatenate([values, values[-2::-1]])
    if kind == "pressure":
        return [Load(pressure_mpa=float(v)) for v in values]
    if kind == "cord":
        return [Load(cord_tension_n=float(v)) for v in values]
    raise ParameterError(f"bulk load kind {kind!r} is not 'pressure' or 'cord'")


def shear_loads(pressure_mpa: float, max_force_n: float, n_steps: int,
                unload: bool = True) -> list[Load]:
    """Shear force ``0 -> max_force_n`` (and back) at a constant pressure."""
    n_steps = integer_at_least("n_steps", n_steps, 1)
    values = np.linspace(0.0, max_force_n, n_steps + 1)
    if unload:
        values = np.concatenate([values, values[-2::-1]])
    return [Load(pressure_mpa=pressure_mpa, shear_force_n=float(v)) for v in values]


def __getattr__(name: str):
    """The ramp's names, importable from here as before :mod:`multiscale.ring.ramp` existed."""
    if name in _RAMP_NAMES:
        from multiscale.ring import ramp

        return getattr(ramp, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
