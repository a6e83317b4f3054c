"""Quasi-static ramps: a sequence of loads, each relaxed from the state before it.

:func:`quasi_static` is a plain loop over two steps per load:

1. the *relax step* (:func:`relax_step`): FIRE-minimise under the load from the last
   state, then, if asked, push an unstable equilibrium along its mode of negative
   curvature and minimise again (:func:`multiscale.ring.checks.unstable_mode`); it
   returns an :class:`Equilibrium`;
2. the *record step* (:func:`record_step`): measure the converged state (cavity, cord,
   contact network, energy) against the step before it and return a :class:`Step`,
   whose :class:`StepRecord` goes into the :class:`Ramp`.

Energy bookkeeping: between converged steps the work of the load (trapezoidal rule in
the load parameter) equals the change of stored energy plus what friction dissipated
(:mod:`multiscale.ring.friction`, from the contacts that slid); the work minus the change
of stored energy is reported as the energy dissipated (friction and snaps together).

With friction the ramp carries the friction's history (:class:`FrictionState`) from each
converged step to the next, and keeps it for every state (:attr:`Ramp.histories`), so a
shear ramp can start from any state of a bulk ramp with the springs it had there.
"""

from __future__ import annotations

import logging
from collections.abc import Sequence
from dataclasses import asdict, dataclass, fields, replace
from pathlib import Path

import numpy as np

from multiscale.errors import ConfigError, ConvergenceError, ParameterError, RingCollapseError
from multiscale.io.json import read_json, write_json_atomic
from multiscale.ring.checks import MAX_ESCAPES, unstable_mode
from multiscale.ring.friction import FrictionState
from multiscale.ring.loads import Load, ShearSetup, grip_forces, kernel_load
from multiscale.ring.model import RingModel
from multiscale.ring.relax import FORCE_TOLERANCE_N, Relaxation

__all__ = ["CONTACT_THRESHOLD_N", "ContactNetwork", "Equilibrium", "Ramp", "Step",
           "StepRecord", "quasi_static", "record_step", "relax_step", "shear_by_displacement",
           "MAX_SHEAR_DISPLACEMENT_MM"]

log = logging.getLogger(__name__)

#: Contacts carrying less than this force (N) do not count in the network.
CONTACT_THRESHOLD_N = 1e-4


# ------------------------------------------------------------------- records
@dataclass(frozen=True)
class StepRecord:
    """One converged load step (mm, N, MPa, N mm).

    ``pressure_equivalent_mpa`` is the pressure ``P`` plus the cord's
    ``T f / (R h)``; ``load_work_nmm`` the work of the load since the previous
    step and ``dissipated_nmm`` that work minus the change of stored energy.
    Under displacement-controlled shear ``shear_displacement_imposed_mm`` is the grip's
    displacement and ``shear_force_n`` the reaction it applies along its direction;
    ``clamp_force_n`` is the clamp's force along that direction (minus the reaction
    when nothing else holds the ring). ``wall_contacts``: touching wall pairs.
    ``friction_dissipated_nmm``: the work friction dissipated in the step (contacts and
    substrate), part of ``dissipated_nmm``.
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
    shear_displacement_imposed_mm: float = 0.0
    clamp_force_n: float = 0.0
    wall_contacts: int = 0
    friction_dissipated_nmm: float = 0.0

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
    ended : str
        Why the loading of a displacement-driven shear stopped: ``"force"`` (the reaction
        reached its largest value), ``"displacement"`` (the largest travel),
        ``"plateau"`` (with friction: the reaction stopped rising, the ring slides on its
        sheet), ``"collapse: ..."`` or ``"not converged: ..."`` (a step FIRE did not
        bring to the tolerance: the loading ends at the last converged state), the same
        two for a bulk ramp run with ``stop_on_failure``; ``""`` for the other ramps.
    histories : tuple of FrictionState, or ()
        With friction: the history at every state.
    """

    kind: str
    steps: tuple
    states: np.ndarray
    model: dict
    shear: ShearSetup | None = None
    ended: str = ""
    histories: tuple = ()

    def column(self, name: str) -> np.ndarray:
        """One field of every step as an array."""
        return np.array([getattr(s, name) for s in self.steps])

    def history(self, i: int) -> FrictionState | None:
        """The friction's history at state ``i`` (None without friction)."""
        return self.histories[i] if self.histories else None

    def to_dict(self) -> dict:
        data = {"kind": self.kind, "model": self.model, "ended": self.ended,
                "shear": None if self.shear is None else self.shear.to_dict(),
                "steps": [asdict(s) for s in self.steps],
                "states": np.asarray(self.states).tolist()}
        if self.histories:
            data["friction_histories"] = [h.to_dict() for h in self.histories]
        return data

    @classmethod
    def from_dict(cls, data: dict) -> Ramp:
        try:
            known = {f.name for f in fields(StepRecord)}
            steps = tuple(StepRecord(**{k: v for k, v in s.items() if k in known})
                          for s in data["steps"])
            shear = None if data.get("shear") is None else ShearSetup.from_dict(data["shear"])
            states = np.asarray(data["states"], dtype=float)
            histories = tuple(FrictionState.from_dict(h, x) for h, x in
                              zip(data.get("friction_histories", ()), states, strict=False))
            return cls(data["kind"], steps, states, data["model"], shear,
                       str(data.get("ended", "")), histories)
        except (AttributeError, KeyError, TypeError, ValueError) as exc:
            raise ConfigError(f"ramp record is malformed ({type(exc).__name__}: {exc})") \
                from None

    def to_json(self, path) -> Path:
        return write_json_atomic(path, self.to_dict())

    @classmethod
    def from_json(cls, path) -> Ramp:
        """The ramp of a JSON file of :meth:`to_json` (a study's ``bulk.json``)."""
        data = read_json(path, "ramp file", "'multiscale study STUDY.toml' (its bulk.json)")
        return cls.from_dict(data)


@dataclass(frozen=True)
class ContactNetwork:
    """The contacts that carry a force: (disk, disk) and (disk, wall) pairs.

    A disk-wall contact names the ring's wall (:attr:`Ring.bonds` index), not the beam
    segment: a disk rolling along a bending wall from one segment to the next is the
    same contact.
    """

    pp: frozenset
    pw: frozenset

    @classmethod
    def at(cls, model: RingModel, x, threshold_n: float) -> ContactNetwork:
        """The network of ``model`` at ``x``: contacts with a force above ``threshold_n``."""
        c = model.contacts(x, threshold_n=threshold_n)
        return cls(frozenset((int(a), int(b)) for a, b in c["pp"]),
                   frozenset((int(a), int(w)) for (a, _), w in zip(c["pw"], c["pw_wall"],
                                                                    strict=True)))

    def changes_to(self, other: ContactNetwork) -> tuple[int, int]:
        """``(broken, formed)``: contacts of ``self`` not in ``other``, and the reverse."""
        return (len(self.pp - other.pp) + len(self.pw - other.pw),
                len(other.pp - self.pp) + len(other.pw - self.pw))


@dataclass(frozen=True, eq=False)
class Equilibrium:
    """What the relax step gives: the converged state under ``load``.

    ``instabilities`` counts the pushes along unstable modes it took; ``start`` is the
    friction's history the step started from (None without friction).
    """

    load: Load
    relaxation: Relaxation
    instabilities: int = 0
    start: FrictionState | None = None

    @property
    def x(self) -> np.ndarray:
        return self.relaxation.x


@dataclass(frozen=True, eq=False)
class Step:
    """What the record step gives: the step's record, its contact network and its state."""

    record: StepRecord
    network: ContactNetwork
    x: np.ndarray


# --------------------------------------------------------------------- steps
def relax_step(model: RingModel, x, load: Load, shear: ShearSetup | None = None,
               force_tolerance_n: float = FORCE_TOLERANCE_N, max_steps: int = 2_000_000,
               stability: bool = False, where: str = "",
               history: FrictionState | None = None) -> Equilibrium:
    """Minimise under ``load`` from ``x``; with ``stability``, escape unstable equilibria.

    With friction the tangential springs count from ``history`` (the previous converged
    state's; default: none at ``x``), also after a push.

    After convergence the Hessian over the free coordinates is tested for a negative
    curvature (:func:`multiscale.ring.checks.unstable_mode`); along one, the state is
    pushed and minimised again, at most :data:`multiscale.ring.checks.MAX_ESCAPES` times.
    """
    kl = kernel_load(model, load, shear)
    history = model.friction_history(x, history)
    if shear is not None and shear.control == "displacement":
        x = shear.impose(x, load.shear_displacement_mm)
    res = model.relax(x, kl, force_tolerance_n, max_steps=max_steps, where=where,
                      history=history)
    escapes = 0
    if stability:
        while escapes < MAX_ESCAPES:
            mode = unstable_mode(model, res.x, kl, history=history)
            if mode is None:
                break
            escapes += 1
            log.info("%s: unstable equilibrium, pushed along its mode (%d)", where, escapes)
            res = model.relax(res.x + mode, kl, force_tolerance_n, max_steps=max_steps,
                              where=where, history=history)
    return Equilibrium(load, res, escapes, history)


def _load_work(before: StepRecord, load: Load, outer_area_mm2: float, cord_length_mm: float,
               shear_displacement_mm: float, height_mm: float) -> float:
    """Work of the load (N mm) from the state of ``before`` to the current one.

    The trapezoidal rule in the load parameter: the mean pressure times ``-h dA_out``,
    the mean tension times minus the cord's lengthening, the mean shear force times the
    loaded segment's displacement.
    """
    return (-(load.pressure_mpa + before.pressure_mpa) / 2 * height_mm
            * (outer_area_mm2 - before.outer_area_mm2)
            - (load.cord_tension_n + before.cord_tension_n) / 2
            * (cord_length_mm - before.cord_length_mm)
            + (load.shear_force_n + before.shear_force_n) / 2
            * (shear_displacement_mm - before.shear_displacement_mm))


def record_step(model: RingModel, index: int, equilibrium: Equilibrium,
                previous: Step | None = None, shear: ShearSetup | None = None,
                contact_threshold_n: float = CONTACT_THRESHOLD_N) -> Step:
    """Measure the converged state of ``equilibrium``, against ``previous`` (None: the first).

    The first step of a ramp has no work, no dissipation and no network change.
    """
    x, load, res = equilibrium.x, equilibrium.load, equilibrium.relaxation
    h = model.height_mm
    clamp = 0.0
    if shear is not None:
        reaction, clamp_vector = grip_forces(model, x, load, shear,
                                             history=equilibrium.start)
        clamp = float(clamp_vector @ np.array(shear.direction))
        if shear.control == "displacement":
            load = replace(load, shear_force_n=reaction)
    cord_len, f = model.cord(x)
    outer = model.outer_area(x)
    u_int = res.internal_energy_nmm
    disp = shear.displacement(x) if shear is not None else 0.0
    network = ContactNetwork.at(model, x, contact_threshold_n)
    if previous is None:
        work, broken, formed, stored = 0.0, 0, 0, 0.0
    else:
        before = previous.record
        work = _load_work(before, load, outer, cord_len, disp, h)
        broken, formed = previous.network.changes_to(network)
        stored = u_int - before.internal_energy_nmm
    record = StepRecord(
        step=index, pressure_mpa=load.pressure_mpa, cord_tension_n=load.cord_tension_n,
        shear_force_n=load.shear_force_n, cord_fraction=f, cord_length_mm=cord_len,
        pressure_equivalent_mpa=(load.pressure_mpa
                                 + load.cord_tension_n * f / (model.ring.outer_radius * h)),
        cavity_area_mm2=model.cavity_area(x), outer_area_mm2=outer,
        shear_displacement_mm=disp, internal_energy_nmm=u_int, load_work_nmm=work,
        dissipated_nmm=work - stored, n_pp=len(network.pp), n_pw=len(network.pw),
        contacts_broken=broken, contacts_formed=formed, rearranged=bool(broken or formed),
        fire_steps=res.n_steps, max_force_n=res.max_force_n,
        instabilities=equilibrium.instabilities,
        shear_displacement_imposed_mm=load.shear_displacement_mm, clamp_force_n=clamp,
        wall_contacts=model.touching_walls(x),
        friction_dissipated_nmm=0.0 if previous is None else res.friction_dissipated_nmm)
    return Step(record, network, x)


# -------------------------------------------------------------------- driver
def _failure(exc: RingCollapseError | ConvergenceError) -> str:
    """``Ramp.ended`` for a ramp that stops at a failed step: ``"collapse: ..."`` or
    ``"not converged: ..."``."""
    what = "collapse" if isinstance(exc, RingCollapseError) else "not converged"
    return f"{what}: {exc}"


def quasi_static(model: RingModel, loads: Sequence[Load], x0=None, shear: ShearSetup | None = None,
                 kind: str = "bulk", force_tolerance_n: float = FORCE_TOLERANCE_N,
                 contact_threshold_n: float = CONTACT_THRESHOLD_N, progress: bool = False,
                 label: str = "", max_steps: int = 2_000_000,
                 stability: bool = False, history: FrictionState | None = None,
                 stop_on_failure: bool = False) -> Ramp:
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
    stability : bool
        After each converged step, test the Hessian of the total potential
        (:meth:`RingModel.stiffness_matrix`) for a negative curvature; if there is
        one the state is an unstable equilibrium (a symmetric ring beyond its
        buckling load): push it along that mode and minimise again
        (:func:`relax_step`). Off here, on in the studies (``stability = true``):
        about 0.04 s a step for the 7-particle ring (352 coordinates: 700 force
        evaluations and one eigenpair), up to seconds when other processes compete
        for the BLAS threads. Of 79 converged states of the 7-particle main job
        checked, one was unstable: the ring pressurised at 0.02 MPa before shear.

    history : FrictionState, optional
        With friction, the history at ``x0`` (default: none, the ring just assembled).
    stop_on_failure : bool
        A step in which the ring collapses or FIRE does not converge ends the ramp at
        the last converged state, and ``Ramp.ended`` says why (as a shear's loading
        ends), instead of raising.

    Raises
    ------
    ConvergenceError, RingCollapseError
        naming the step and the load (unless ``stop_on_failure``).
    """
    x = model.initial_state() if x0 is None else np.array(x0, dtype=float)
    iterator = loads
    if progress:
        from tqdm import tqdm

        iterator = tqdm(loads, desc=label or kind, unit="step", leave=False)
    steps: list[Step] = []
    histories: list[FrictionState] = []
    previous = None
    ended = ""
    for i, load in enumerate(iterator):
        where = f"{label + ' ' if label else ''}{kind} step {i} ({load.describe()})"
        try:
            equilibrium = relax_step(model, x, load, shear, force_tolerance_n, max_steps,
                                     bool(stability), where, history)
        except (RingCollapseError, ConvergenceError) as exc:
            if not stop_on_failure or not steps:
                raise
            ended = _failure(exc)
            log.warning("%s: the ramp stops at step %d (%s)", label or kind, i, exc)
            break
        previous = record_step(model, i, equilibrium, previous, shear, contact_threshold_n)
        steps.append(previous)
        x = previous.x
        history = equilibrium.relaxation.history
        if history is not None:
            histories.append(history)
    return Ramp(kind, tuple(s.record for s in steps), np.array([s.x for s in steps]),
                model.describe(), shear, ended, tuple(histories))


#: Default largest travel of the driven element, mm: 10 % of the cavity's radius, far
#: beyond the strains of a G fit (the paper's gamma reaches ~0.1) and before a
#: frictionless ring, a mechanism in shear, folds its cells.
MAX_SHEAR_DISPLACEMENT_MM = 10.0
#: Largest displacement step of a shear ramp with friction, mm.
FRICTION_STEP_MM = 0.5
#: With friction, the loading ends where a step's stiffness (its rise in reaction over its
#: displacement) falls below this fraction of the first step's: the ring slides on its
#: sheet at a nearly constant force (the 7-particle ring: 0.5-0.6 N from about 2 mm on),
#: a plateau that more travel only lengthens (each of its steps costs 10^5-10^6 FIRE
#: steps) and that the small-strain G does not read.
PLATEAU_FRACTION = 0.02


def shear_by_displacement(model: RingModel, x0, base: Load, max_force_n: float, steps: int,
                          unload: bool = True,
                          max_displacement_mm: float = MAX_SHEAR_DISPLACEMENT_MM,
                          first_step_mm: float = 0.02,
                          force_tolerance_n: float = FORCE_TOLERANCE_N,
                          contact_threshold_n: float = CONTACT_THRESHOLD_N,
                          stability: bool = False, progress: bool = False, label: str = "",
                          max_steps: int = 2_000_000, fixed_cell: int = 0,
                          history: FrictionState | None = None,
                          max_step_mm: float | None = None,
                          plateau_fraction: float | None = None) -> Ramp:
    """A displacement-controlled shear ramp from the equilibrium ``x0`` under ``base``.

    The bottom cell's straight outer element is clamped at its place in ``x0``, the top
    cell's driven along its initial tangent (:class:`ShearSetup`, ``"displacement"``);
    the cord or pressure of ``base`` stays on. The displacement grows in steps sized so
    that the reaction rises by about ``max_force_n / steps`` each (from the secant of the
    last step, between half and twice the last step), until the reaction reaches
    ``max_force_n`` or the displacement ``max_displacement_mm`` (the last step is cut to
    end there); with ``unload`` the same displacements are then taken back to zero. The
    first state (u = 0) is recorded too. A step in which the ring collapses (a cell
    folds: the frictionless ring is a mechanism in shear) ends the loading branch there:
    it is logged, the ramp unloads from the last converged state, and
    ``Ramp.ended`` says so; so does a step that FIRE cannot bring to the tolerance (a
    frictional ring creeping on its plateau). With friction, ``history`` is the
    friction's at ``x0`` (a bulk ramp's :meth:`Ramp.history`), carried through the ramp.
    ``max_step_mm`` caps the displacement step (default: none; :data:`FRICTION_STEP_MM` with
    friction, whose return mapping integrates the slip over a step: a ring sliding on its
    sheet at a constant force would otherwise double its steps to millimetres).
    ``plateau_fraction`` ends the loading where a step's stiffness falls below that fraction
    of the first step's (``Ramp.ended = "plateau"``; default: none; :data:`PLATEAU_FRACTION`
    with friction).
    """
    if max_force_n <= 0 or steps < 1 or max_displacement_mm <= 0:
        raise ParameterError(f"shear needs max_force_n > 0, steps >= 1 and "
                             f"max_displacement_mm > 0, got {max_force_n!r}, {steps!r} and "
                             f"{max_displacement_mm!r}")
    setup = ShearSetup.at(model, x0, fixed_cell=fixed_cell, control="displacement")
    target = max_force_n / steps
    if plateau_fraction is None and model.friction.active:
        plateau_fraction = PLATEAU_FRACTION
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=2 * steps if unload else steps, desc=label or "shear", unit="step",
                   leave=False)
    records: list[Step] = []
    histories: list[FrictionState] = []
    x = np.array(x0, dtype=float)
    ended = "force"

    def advance(u: float) -> Step:
        nonlocal x, history
        load = replace(base, shear_force_n=0.0, shear_displacement_mm=float(u))
        where = f"{label + ' ' if label else ''}shear step {len(records)} ({load.describe()})"
        eq = relax_step(model, x, load, setup, force_tolerance_n, max_steps, bool(stability),
                        where, history)
        step = record_step(model, len(records), eq, records[-1] if records else None, setup,
                           contact_threshold_n)
        records.append(step)
        x = step.x
        history = eq.relaxation.history
        if history is not None:
            histories.append(history)
        if bar is not None:
            bar.update(1)
        return step

    try:
        advance(0.0)
        u, du = 0.0, min(float(first_step_mm), max_displacement_mm)
        path = [0.0]
        while True:
            try:
                step = advance(u + du)
            except (RingCollapseError, ConvergenceError) as exc:
                ended = _failure(exc)
                log.warning("%s: the loading stops at u = %.4g mm (%s)", label or "shear", u,
                            exc)
                break
            u += du
            path.append(u)
            force = step.record.shear_force_n
            if force >= max_force_n:
                break
            if u >= max_displacement_mm * (1.0 - 1e-12):
                ended = "displacement"
                break
            rise = force - records[-2].record.shear_force_n
            # the first step's stiffness: its reaction over its displacement
            if plateau_fraction is not None and len(path) > 2 and rise < (
                    plateau_fraction * records[1].record.shear_force_n / path[1] * du):
                ended = "plateau"
                break
            du = float(np.clip(target * du / rise, 0.5 * du, 2.0 * du)) if rise > 0 else 2 * du
            if max_step_mm is not None:
                du = min(du, max_step_mm)
            elif model.friction.active:
                du = min(du, FRICTION_STEP_MM)
            du = min(du, max_displacement_mm - u)
        if unload:
            for back in path[-2::-1]:
                advance(back)
    finally:
        if bar is not None:
            bar.close()
    return Ramp("shear", tuple(s.record for s in records), np.array([s.x for s in records]),
                model.describe(), setup, ended, tuple(histories))
