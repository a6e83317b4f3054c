r"""Loads on the ring (DESIGN.md section 3, "Loads").

Every load is a potential added to the ring's energy:

- hydrostatic pressure :math:`P` on the outer wall: :math:`+P h A_{out}`
  (:math:`A_{out}` the area inside the outer wall's centre-line);
- a cord of tension :math:`T` around the convex hull of the outer nodes:
  :math:`+T \times` the hull's perimeter; it presses only where it touches and
  its equivalent pressure is :math:`P = T f/(R h)` (Pashine et al. 2023), with
  :math:`f` the fraction of the outer wall it touches;
- shear: the two nodes of the bottom cell's middle outer segment are fixed and
  a dead force :math:`F` (half on each node) acts on the opposite cell's middle
  outer segment along that segment (tangential), :math:`-F\cdot u`.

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

__all__ = ["NO_LOAD", "KernelLoad", "Load", "ShearSetup", "bulk_loads", "kernel_load",
           "shear_loads"]

#: Names that moved to :mod:`multiscale.ring.ramp`, still importable from here.
_RAMP_NAMES = ("CONTACT_THRESHOLD_N", "Ramp", "StepRecord", "quasi_static")


@dataclass(frozen=True)
class Load:
    """One load state: pressure (MPa), cord tension (N), shear force (N)."""

    pressure_mpa: float = 0.0
    cord_tension_n: float = 0.0
    shear_force_n: float = 0.0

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
        return ", ".join(parts) or "no load"


@dataclass(frozen=True, eq=False)
class ShearSetup:
    """Where the shear acts: fixed and loaded nodes, force direction, reference positions."""

    fixed_cell: int
    loaded_cell: int
    fixed_nodes: tuple
    loaded_nodes: tuple
    direction: tuple
    reference: tuple

    @classmethod
    def at(cls, model: RingModel, x, fixed_cell: int = 0) -> ShearSetup:
        """The shear set-up of ``model`` in state ``x``: cell ``fixed_cell`` at the bottom."""
        ring = model.ring
        if ring.n_cells % 2:
            raise ParameterError(f"shear needs an even number of cells (a cell opposite the "
                                 f"fixed one), got n_cells = {ring.n_cells}")
        loaded_cell = (fixed_cell + ring.n_cells // 2) % ring.n_cells
        fixed = tuple(int(i) for i in ring.bonds[ring.middle_outer_bond(fixed_cell)])
        loaded = tuple(int(i) for i in ring.bonds[ring.middle_outer_bond(loaded_cell)])
        x = np.asarray(x)
        d = x[loaded[1]] - x[loaded[0]]
        d = d / np.linalg.norm(d)
        return cls(fixed_cell, loaded_cell, fixed, loaded, tuple(d.tolist()),
                   tuple(map(tuple, x[list(loaded)].tolist())))

    def displacement(self, x) -> float:
        """Mean displacement of the loaded nodes along the force, mm."""
        x = np.asarray(x)[list(self.loaded_nodes)]
        return float(np.mean((x - np.array(self.reference)) @ np.array(self.direction)))

    def to_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict) -> ShearSetup:
        return cls(int(data["fixed_cell"]), int(data["loaded_cell"]),
                   tuple(data["fixed_nodes"]), tuple(data["loaded_nodes"]),
                   tuple(data["direction"]), tuple(map(tuple, data["reference"])))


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
    """

    p_h: float = 0.0
    tension: float = 0.0
    nodes: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    forces: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    reference: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    fixed: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))


#: The kernel arrays of no load (the default of the energy, relaxation and Hessian).
NO_LOAD = KernelLoad()


def kernel_load(model: RingModel, load: Load, shear: ShearSetup | None = None) -> KernelLoad:
    """The arrays of ``load`` for the compiled kernels."""
    p_h = load.pressure_mpa * model.height_mm
    if shear is None:
        if load.shear_force_n:
            raise ParameterError("a shear force needs a ShearSetup (fixed and loaded nodes)")
        return KernelLoad(p_h=p_h, tension=load.cord_tension_n)
    d = np.array(shear.direction)
    forces = np.tile(0.5 * load.shear_force_n * d, (2, 1))
    return KernelLoad(p_h=p_h, tension=load.cord_tension_n,
                      nodes=np.array(shear.loaded_nodes, dtype=np.int64), forces=forces,
                      reference=np.array(shear.reference, dtype=float),
                      fixed=np.array(shear.fixed_nodes, dtype=np.int64))


def bulk_loads(maximum: float, n_steps: int, unload: bool = True, kind: str = "pressure",
               start: float = 0.0) -> list[Load]:
    """A ramp ``start -> maximum`` in ``n_steps`` equal steps, and back if ``unload``.

    ``kind``: ``"pressure"`` (MPa) or ``"cord"`` (tension, N).
    """
    n_steps = integer_at_least("n_steps", n_steps, 1)
    values = np.linspace(start, maximum, n_steps + 1)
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
