r"""Loads on the ring and the quasi-static driver (DESIGN.md section 3, "Loads").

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

:func:`quasi_static` applies a sequence of loads, each step a FIRE minimisation
from the previous state, and records each converged state (:class:`Ramp`).
Between converged steps the work of the load (trapezoidal rule in the load
parameter) equals the change of stored energy when the contact network does
not change; the difference is reported as the energy dissipated (a snap).
"""

from __future__ import annotations

import json
import logging
from collections.abc import Sequence
from dataclasses import asdict, dataclass, fields
from pathlib import Path

import numpy as np

from multiscale._validate import finite_number, integer_at_least
from multiscale.errors import ConfigError, ParameterError
from multiscale.io.json import write_json_atomic
from multiscale.ring.model import FORCE_TOLERANCE_N, KernelLoad, RingModel

__all__ = ["Load", "Ramp", "ShearSetup", "StepRecord", "bulk_loads", "quasi_static",
           "shear_loads"]

log = logging.getLogger(__name__)

#: Contacts carrying less than this force (N) do not count in the network.
CONTACT_THRESHOLD_N = 1e-4


@dataclass(frozen=True)
class Load:
    """One load state: pressure (MPa), cord tension (N), shear force (N)."""

    pressure_mpa: float = 0.0
    cord_tension_n: float = 0.0
    shear_force_n: float = 0.0

    def __post_init__(self):
        for f in fields(self):
            object.__setattr__(self, f.name, finite_number(f.name, getattr(self, f.name)))
        if self.pressure_mpa < 0 or self.cord_tension_n < 0:
            raise ParameterError(f"pressure and cord tension must be >= 0, got "
                                 f"{self.pressure_mpa} MPa and {self.cord_tension_n} N")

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


# ------------------------------------------------------------------- records
@dataclass(frozen=True)
class StepRecord:
    """One converged load step (mm, N, MPa, N mm).

    ``pressure_equivalent_mpa`` is the pressure ``P`` plus the cord's
    ``T f / (R h)``; ``load_work_nmm`` the work of the load since the previous
    step and ``dissipated_nmm`` that work minus the change of stored energy.
    """

    step: int
    pressure_mpa: float
    cord_tension_n: float
    shear_force_n: float
    cord_fraction: float
    cord_length_mm: float
    pressure_equivalent_mpa: float
    cavity_area_mm2: float
    outer_area_mm2: float
    shear_displacement_mm: float
    internal_energy_nmm: float
    load_work_nmm: float
    dissipated_nmm: float
    n_pp: int
    n_pw: int
    contacts_broken: int
    contacts_formed: int
    rearranged: bool
    fire_steps: int
    max_force_n: float
    instabilities: int = 0

    @property
    def load(self) -> Load:
        return Load(self.pressure_mpa, self.cord_tension_n, self.shear_force_n)


@dataclass(frozen=True, eq=False)
class Ramp:
    """A quasi-static load path: the records and the converged states.

    Attributes
    ----------
    kind : str
        ``"bulk"`` or ``"shear"``.
    steps : tuple of StepRecord
    states : (S, n_nodes + n_disks, 2) array
    model : dict
        :meth:`RingModel.describe` of the model.
    shear : ShearSetup or None
    """

    kind: str
    steps: tuple
    states: np.ndarray
    model: dict
    shear: ShearSetup | None = None

    def column(self, name: str) -> np.ndarray:
        """One field of every step as an array."""
        return np.array([getattr(s, name) for s in self.steps])

    def to_dict(self) -> dict:
        return {"kind": self.kind, "model": self.model,
                "shear": None if self.shear is None else self.shear.to_dict(),
                "steps": [asdict(s) for s in self.steps],
                "states": np.asarray(self.states).tolist()}

    @classmethod
    def from_dict(cls, data: dict) -> Ramp:
        try:
            steps = tuple(StepRecord(**s) for s in data["steps"])
            shear = None if data.get("shear") is None else ShearSetup.from_dict(data["shear"])
            return cls(data["kind"], steps, np.asarray(data["states"], dtype=float),
                       data["model"], shear)
        except (KeyError, TypeError, ValueError) as exc:
            raise ConfigError(f"ramp record is malformed ({type(exc).__name__}: {exc})") \
                from None

    def to_json(self, path) -> Path:
        return write_json_atomic(path, self.to_dict())

    @classmethod
    def from_json(cls, path) -> Ramp:
        try:
            data = json.loads(Path(path).read_text(encoding="utf-8"))
        except (OSError, json.JSONDecodeError) as exc:
            raise ConfigError(f"ramp file {str(path)!r} cannot be read: {exc}") from None
        return cls.from_dict(data)


def _network(model: RingModel, x, threshold: float) -> frozenset:
    c = model.contacts(x, threshold_n=threshold)
    return frozenset([("pp", int(a), int(b)) for a, b in c["pp"]]
                     + [("pw", int(a), int(b)) for a, b in c["pw"]])


#: Largest push (mm) along an unstable mode, and how many pushes a step may take.
ESCAPE_AMPLITUDE_MM = 0.05
MAX_ESCAPES = 10
#: Finite-difference step of the stability check's Hessian (mm). Contacts make the
#: potential only piecewise smooth; steps of 1e-6-1e-8 mm gave step-dependent negative
#: eigenvalues of tens of N/mm at converged shear states, 1e-9 mm none.
STABILITY_STEP_MM = 1e-9
#: Length (mm) of the energy probe that confirms a negative curvature.
PROBE_MM = 1e-3


def _unstable_mode(model: RingModel, x, kl, threshold: float = 1e-2):
    """A displacement along a negative curvature of the potential at ``x``, or None.

    The lowest eigenpair of the Hessian over the free coordinates (fixed nodes
    excluded: their rows carry no force) at ``STABILITY_STEP_MM``; a candidate with
    eigenvalue below ``-threshold`` (N/mm) is confirmed by the energy itself, the
    second difference along the mode over ``PROBE_MM``, so that finite-difference
    noise at contacts cannot push a stable state. The push goes to the lower side.
    """
    from scipy.linalg import eigh

    free = np.ones(len(x), dtype=bool)
    free[np.asarray(kl.fixed, dtype=np.int64)] = False
    dofs = np.flatnonzero(np.repeat(free, 2))
    h = model.stiffness_matrix(x, kl, step_mm=STABILITY_STEP_MM, dofs=dofs)
    w, v = eigh(h, subset_by_index=[0, 0])
    if w[0] >= -threshold:
        return None
    mode = np.zeros(x.size)
    mode[dofs] = v[:, 0]
    mode = mode.reshape(-1, 2) / np.abs(v[:, 0]).max()
    e0 = model.energy_and_forces(x, kl)[0]
    ep = model.energy_and_forces(x + PROBE_MM * mode, kl)[0]
    em = model.energy_and_forces(x - PROBE_MM * mode, kl)[0]
    if (ep + em - 2.0 * e0) / PROBE_MM**2 >= -threshold:
        return None
    return ESCAPE_AMPLITUDE_MM * (mode if ep < em else -mode)


def quasi_static(model: RingModel, loads: Sequence[Load], x0=None, shear: ShearSetup | None = None,
                 kind: str = "bulk", force_tolerance_n: float = FORCE_TOLERANCE_N,
                 contact_threshold_n: float = CONTACT_THRESHOLD_N, progress: bool = False,
                 label: str = "", max_steps: int = 2_000_000,
                 stability: bool | None = None) -> Ramp:
    """Apply ``loads`` one after the other, each a FIRE minimisation from the last state.

    Parameters
    ----------
    model : RingModel
    loads : sequence of Load
    x0 : (N + D, 2) array, optional
        Start (default: the model's initial state).
    shear : ShearSetup, optional
        Needed for shear forces; fixes its two nodes.
    kind : str
        Recorded in the result.
    force_tolerance_n : float
        Convergence: the largest force on a node or disk below this (N).
    contact_threshold_n : float
        Contacts with a smaller force are not counted in the network.
    progress : bool
        Show a tqdm progress bar.
    stability : bool, optional
        After each converged step, test the Hessian of the total potential
        (:meth:`RingModel.stiffness_matrix`) for a negative curvature; if there is
        one the state is an unstable equilibrium (a symmetric ring beyond its
        buckling load): push it along that mode and minimise again
        (:func:`_unstable_mode`). Off here, on in the studies (``stability = true``):
        about 0.04 s a step for the 7-particle ring (352 coordinates: 700 force
        evaluations and one eigenpair), up to seconds when other processes compete
        for the BLAS threads. Of 79 converged states of the 7-particle main job
        checked, one was unstable: the ring pressurised at 0.02 MPa before shear.

    Raises
    ------
    ConvergenceError, RingCollapseError
        naming the step and the load.
    """
    x = model.initial_state() if x0 is None else np.array(x0, dtype=float)
    if stability is None:
        stability = False
    h = model.height_mm
    r_out = model.ring.outer_radius
    records, states = [], []
    prev = None
    iterator = loads
    if progress:
        from tqdm import tqdm

        iterator = tqdm(loads, desc=label or kind, unit="step", leave=False)
    for i, load in enumerate(iterator):
        where = f"{label + ' ' if label else ''}{kind} step {i} ({load.describe()})"
        kl = kernel_load(model, load, shear)
        res = model.relax(x, kl, force_tolerance_n, max_steps=max_steps, where=where)
        escapes = 0
        if stability:
            while escapes < MAX_ESCAPES:
                mode = _unstable_mode(model, res.x, kl)
                if mode is None:
                    break
                escapes += 1
                log.info("%s: unstable equilibrium, pushed along its mode (%d)", where, escapes)
                res = model.relax(res.x + mode, kl, force_tolerance_n, max_steps=max_steps,
                                  where=where)
        x = res.x
        cord_len, f = model.cord(x)
        outer = model.outer_area(x)
        u_int = res.internal_energy_nmm
        disp = shear.displacement(x) if shear is not None else 0.0
        network = _network(model, x, contact_threshold_n)
        n_pp = sum(1 for c in network if c[0] == "pp")
        if prev is None:
            work, broken, formed = 0.0, 0, 0
        else:
            pl, pr = prev["load"], prev["record"]
            work = (-(load.pressure_mpa + pl.pressure_mpa) / 2 * h * (outer - pr.outer_area_mm2)
                    - (load.cord_tension_n + pl.cord_tension_n) / 2
                    * (cord_len - pr.cord_length_mm)
                    + (load.shear_force_n + pl.shear_force_n) / 2
                    * (disp - pr.shear_displacement_mm))
            broken = len(prev["network"] - network)
            formed = len(network - prev["network"])
        de = u_int - (prev["record"].internal_energy_nmm if prev else u_int)
        rec = StepRecord(
            step=i, pressure_mpa=load.pressure_mpa, cord_tension_n=load.cord_tension_n,
            shear_force_n=load.shear_force_n, cord_fraction=f, cord_length_mm=cord_len,
            pressure_equivalent_mpa=load.pressure_mpa + load.cord_tension_n * f / (r_out * h),
            cavity_area_mm2=model.cavity_area(x), outer_area_mm2=outer,
            shear_displacement_mm=disp, internal_energy_nmm=u_int, load_work_nmm=work,
            dissipated_nmm=work - de, n_pp=n_pp, n_pw=len(network) - n_pp,
            contacts_broken=broken, contacts_formed=formed, rearranged=bool(broken or formed),
            fire_steps=res.n_steps, max_force_n=res.max_force_n, instabilities=escapes)
        records.append(rec)
        states.append(x.copy())
        prev = {"load": load, "record": rec, "network": network}
    return Ramp(kind, tuple(records), np.array(states), model.describe(), shear)

