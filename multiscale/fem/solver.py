r"""The discrete model and its Newton load stepping (DESIGN.md section 5).

A :class:`Model` holds a mesh, its parts (each a subdomain with a material and
a law), the part height h, the contacts and a few extra unknowns (rigid plate
translations). Its residual is

.. math:: r(u) = h f_\mathrm{int}(u) + r_c(u) - f_\mathrm{ext},

and :func:`solve` follows a list of loads with Newton's method: at each load the
prescribed values are set, then :math:`K_{ff}\,\Delta u_f = -r_f` until
:math:`\lVert r_f\rVert \le \mathrm{rtol}\cdot\mathrm{scale}` (scale: the larger of
the applied forces and the reactions). A load step that does not converge is
retried in halves (``max_cutbacks`` times); if it still fails,
:class:`~multiscale.errors.ConvergenceError` names the load step, the load and
the residual. No numbers come out of a failed solve.

Node-to-segment contact pairs each slave node with its nearest master edge, and
next to a vertex of the master polygon that choice, and the direction of the
node's force, jumps (:mod:`multiscale.fem.contact`). When the pairing of an
iteration comes back, for the second time, to one of an earlier iteration after
it had changed, Newton's method is cycling between the two sides of a vertex
(once may be the transient of a forming contact); the pairing is then held for
the rest of the load step, which makes the residual smooth, and the step
converges to the equilibrium with that pairing. It is accepted if the held pairing
is still adjacent to the nearest one (:meth:`NodeToSegment.pairing_holds`: each
node's edge shares a vertex with its nearest edge), i.e. if the node sits at the
vertex where the polygon's normal is set-valued and either edge's normal is a
valid one; otherwise the pairing is released and the iterations go on.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field
from functools import partial

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from skfem import Basis, ElementTriP1, ElementVector, asm

from multiscale.errors import ConvergenceError, ParameterError
from multiscale.fem._condensed import Condensation, contact_problem
from multiscale.fem._condensed_friction import small_problem
from multiscale.fem.elasticity import (
    linear_elasticity,
    neo_hookean,
    stress_small_strain,
    von_mises_plane,
)

__all__ = ["LAWS", "LINEAR_SOLVERS", "METHODS", "NewtonOptions", "Part", "Model", "StepResult",
           "Timings", "solve"]

log = logging.getLogger(__name__)

#: Constitutive laws of a part.
LAWS = ("linear", "neo-hookean")
#: Sparse direct solvers of the Newton updates: SuperLU with a column ordering
#: (``permc_spec``), in symmetric mode (the tangent is symmetric).
LINEAR_SOLVERS = {"superlu-mmd": "MMD_AT_PLUS_A", "superlu-colamd": "COLAMD",
                  "superlu-mmd-ata": "MMD_ATA"}
#: Iterations at one load: Newton's method on the whole system (``damping`` > 0: its
#: damped form), or the contacts condensed onto their nodes with one factorisation of
#: the bodies' stiffness per ramp (:mod:`multiscale.fem._condensed`; linear parts).
METHODS = ("newton", "condensed")


@dataclass(frozen=True)
class Part:
    """A subdomain of the mesh with its material and law."""

    subdomain: str
    material: object
    law: str = "linear"

    def __post_init__(self):
        if self.law not in LAWS:
            raise ParameterError(f"law must be one of {', '.join(LAWS)}, got {self.law!r}")


@dataclass(frozen=True)
class NewtonOptions:
    """Tolerances of the Newton iteration.

    ``rtol``: residual over scale; ``max_iterations`` per attempt;
    ``max_cutbacks``: how many times a failing load increment is halved;
    ``linear_solver``: one of :data:`LINEAR_SOLVERS`;
    ``damping``: the first Levenberg-Marquardt factor lambda (0: plain Newton, the
    default; > 0: the globalised iteration of :func:`solve`, then ``max_iterations``
    counts every linear solve, rejected trials included);
    ``max_gap_change_mm``: with damping, a trial that changes a contact gap by more than
    this (linearised, mm) is rejected as if it raised the energy (a body must not be
    thrown through another, where the penalty energy would be low again);
    ``method``: one of :data:`METHODS`;
    ``working_gap_mm``: with ``method="condensed"``, the slave nodes open by more than
    this (mm) are left out of the small contact problem of an iteration (the work, not
    the answer: one that closes enters at the next iteration).
    """

    rtol: float = 1e-6
    max_iterations: int = 30
    max_cutbacks: int = 4
    linear_solver: str = "superlu-mmd"
    damping: float = 0.0
    max_gap_change_mm: float = float("inf")
    method: str = "newton"
    working_gap_mm: float = 0.05

    def __post_init__(self):
        if self.method not in METHODS:
            raise ParameterError(f"method must be one of {', '.join(METHODS)}, got "
                                 f"{self.method!r}")
        if not self.working_gap_mm > 0.0:
            raise ParameterError(f"working_gap_mm must be > 0 mm, got {self.working_gap_mm!r}")
        if self.linear_solver not in LINEAR_SOLVERS:
            raise ParameterError(f"linear_solver must be one of {', '.join(LINEAR_SOLVERS)}, "
                                 f"got {self.linear_solver!r}")
        if not (np.isfinite(self.damping) and self.damping >= 0.0):
            raise ParameterError(f"damping must be a finite number >= 0, got {self.damping!r}")
        if not self.max_gap_change_mm > 0.0:
            raise ParameterError(f"max_gap_change_mm must be > 0 mm, got "
                                 f"{self.max_gap_change_mm!r}")


@dataclass
class Timings:
    """Wall-clock seconds spent in the parts of the Newton iterations.

    ``assembly`` includes ``contact_search`` (the contacts' pairing, gaps and
    linearisation); ``factorisation`` includes the triangular solves (and so
    ``condensation``, the flexibility's columns of the condensed method);
    ``contact_problem``: the condensed method's small dense contact problems.
    """

    assembly: float = 0.0
    contact_search: float = 0.0
    factorisation: float = 0.0
    condensation: float = 0.0
    contact_problem: float = 0.0
    #: linear updates: Newton iterations (the damped iteration: every trial and
    #: active-set pass), condensed: outer iterations
    iterations: int = 0
    #: sparse LU factorisations, and right-hand sides solved with them
    factorisations: int = 0
    solves: int = 0
    total: float = 0.0
    #: load steps (or cutbacks) in which a cycling contact pairing was held
    held_pairings: int = 0
    #: condensed method with friction: Tresca-to-Coulomb fixed-point iterations (small
    #: problems solved with given slip limits), summed over the outer iterations
    fixed_point_iterations: int = 0


@dataclass(frozen=True, eq=False)
class StepResult:
    """The converged state at one load.

    Attributes
    ----------
    load : float
    u : (n_dofs,) displacements (mm) then the extra unknowns
    reactions : (n_dofs,) residual without the external load (forces, N)
    iterations : int   Newton iterations, cutbacks included
    residual : float   final residual norm, N
    contacts : list of ContactState
    """

    load: float
    u: np.ndarray
    reactions: np.ndarray
    iterations: int
    residual: float
    contacts: list = field(default_factory=list)


class Model:
    """Mesh, parts, contacts and extra unknowns of one virtual experiment.

    Parameters
    ----------
    fem_mesh : multiscale.fem.meshing.FemMesh
    parts : sequence of Part
    thickness_mm : float
        Height h of the parts (out of plane).
    n_extra : int
        Unknowns after the displacements (rigid plates), indices ``basis.N + i``.
    """

    def __init__(self, fem_mesh, parts, thickness_mm: float, n_extra: int = 0):
        self.fem_mesh = fem_mesh
        self.mesh = fem_mesh.mesh
        self.thickness_mm = float(thickness_mm)
        self.basis = Basis(self.mesh, ElementVector(ElementTriP1()))
        self.n_u = self.basis.N
        self.n_dofs = self.n_u + int(n_extra)
        self.parts = list(parts)
        self.contacts = []
        self._part_bases = [Basis(self.mesh, self.basis.elem,
                                  elements=fem_mesh.elements(p.subdomain)) for p in self.parts]
        stiffness = sp.csr_matrix((self.n_u, self.n_u))
        for part, basis in zip(self.parts, self._part_bases, strict=True):
            if part.law == "linear":
                stiffness = stiffness + asm(linear_elasticity(part.material), basis)
        self._linear = self._pad(stiffness * self.thickness_mm)
        self.nonlinear = any(p.law != "linear" for p in self.parts)
        self._regularisation = None

    # ------------------------------------------------------------ helpers
    @property
    def points(self) -> np.ndarray:
        return self.mesh.p.T

    @property
    def nodal_dofs(self) -> np.ndarray:
        """(2, n_nodes) dof indices of the nodes."""
        return self.basis.nodal_dofs

    def node_dofs(self, nodes, component=None) -> np.ndarray:
        """Dofs of ``nodes``: both components, or component 0 (x) / 1 (y)."""
        nodes = np.asarray(nodes)
        if component is None:
            return self.nodal_dofs[:, nodes].T.ravel()
        return self.nodal_dofs[component, nodes]

    def add_contact(self, contact) -> None:
        self.contacts.append(contact)

    def set_regularisation(self, dofs, stiffness_n_per_mm) -> None:
        """Add ``stiffness_n_per_mm`` to the diagonal of the tangent at ``dofs`` (not to the
        residual), in place of any set before.

        A body held only by contacts that are still open has rigid motions without
        stiffness; this keeps the Newton updates defined. The residual is exact, so the
        converged state does not depend on it (only the rate at which the iterations
        reach it, where the true stiffness is comparable).
        """
        dofs = np.asarray(dofs, dtype=int)
        values = np.broadcast_to(np.asarray(stiffness_n_per_mm, float), dofs.shape)
        self._regularisation = sp.csr_matrix((values, (dofs, dofs)),
                                             shape=(self.n_dofs, self.n_dofs))

    def add_linear_penalty(self, rows, stiffness_n_per_mm) -> None:
        r"""Add the energy :math:`\tfrac12 \sum_j k_j (c_j \cdot u)^2` of linear
        constraints ``rows`` (m, n_dofs), sparse, each held by a spring ``k_j`` (N/mm):
        in the forces and the tangent (a real stiffness, unlike the regularisation)."""
        rows = sp.csr_matrix(rows)
        k = np.broadcast_to(np.asarray(stiffness_n_per_mm, float), (rows.shape[0],))
        self._linear = (self._linear + rows.T @ sp.diags(k) @ rows).tocsr()

    def energy(self, u: np.ndarray, states, external: np.ndarray) -> float:
        r"""Total potential energy, N mm: :math:`\tfrac12 u^T K u + \sum \tfrac12 k
        \langle -g\rangle^2 - f_\mathrm{ext}\cdot u` (linear parts only; the
        regularisation is not part of it)."""
        if self.nonlinear:
            raise ParameterError("the energy is written for linear parts only")
        contact = sum(0.5 * float(s.stiffness @ s.penetration ** 2) for s in states)
        return 0.5 * float(u @ (self._linear @ u)) + contact - float(external @ u)

    def _pad(self, matrix):
        extra = self.n_dofs - self.n_u
        return sp.block_diag([matrix, sp.csr_matrix((extra, extra))], format="csr") \
            if extra else matrix.tocsr()

    def displacement(self, u: np.ndarray) -> np.ndarray:
        """Nodal displacements (n_nodes, 2) from the unknowns."""
        return u[self.nodal_dofs.T]

    # ------------------------------------------------------------ physics
    def internal(self, u: np.ndarray):
        """(h f_int(u), h K(u)), both padded to n_dofs (K with the regularisation)."""
        force = self._linear @ u
        stiffness = self._linear
        if self._regularisation is not None:
            stiffness = stiffness + self._regularisation
        if self.nonlinear:
            du = u[: self.n_u]
            for part, basis in zip(self.parts, self._part_bases, strict=True):
                if part.law == "linear":
                    continue
                residual, tangent = neo_hookean(part.material)
                disp = basis.interpolate(du)
                force = force + np.pad(asm(residual, basis, disp=disp),
                                       (0, self.n_dofs - self.n_u)) * self.thickness_mm
                stiffness = stiffness + self._pad(asm(tangent, basis, disp=disp)
                                                  * self.thickness_mm)
        return force, stiffness

    def contact_states(self, u: np.ndarray, pairings=None) -> list:
        """The contacts' states at ``u``, with the given ``pairings`` (one per contact,
        as ``ContactState.pairing``) or, if None, each node on its nearest edge."""
        pairings = [None] * len(self.contacts) if pairings is None else pairings
        return [c.evaluate(u, p) for c, p in zip(self.contacts, pairings, strict=True)]

    @property
    def frictional(self) -> bool:
        """Whether a contact has Coulomb friction (``friction`` > 0)."""
        return any(getattr(c, "friction", 0.0) > 0.0 for c in self.contacts)

    def commit(self, states, u: np.ndarray) -> None:
        """Make the converged ``states`` at ``u`` the contacts' slip history (friction;
        a no-op for frictionless contacts)."""
        for contact, state in zip(self.contacts, states, strict=True):
            commit = getattr(contact, "commit", None)
            if commit is not None:
                commit(state, u)

    def pairings_hold(self, u: np.ndarray, pairings) -> bool:
        """Whether held ``pairings`` are still valid at ``u`` (``pairing_holds``)."""
        return all(c.pairing_holds(u, p) for c, p in zip(self.contacts, pairings, strict=True))

    def von_mises(self, u: np.ndarray) -> np.ndarray:
        """Element-wise von Mises stress (n_elements,), MPa (Cauchy stress for neo-Hookean)."""
        out = np.zeros(self.mesh.nelements)
        for part, basis in zip(self.parts, self._part_bases, strict=True):
            gradient = basis.interpolate(u[: self.n_u]).grad  # (2, 2, n_el, n_qp)
            if part.law == "linear":
                strain = 0.5 * (gradient + np.swapaxes(gradient, 0, 1))
                stress = stress_small_strain(part.material, strain)
            else:
                f = gradient + np.eye(2)[:, :, None, None]
                j = f[0, 0] * f[1, 1] - f[0, 1] * f[1, 0]
                lam, mu = part.material.lame_lambda_mpa, part.material.shear_modulus_mpa
                b = np.einsum("ik...,jk...->ij...", f, f)
                stress = (mu * (b - np.eye(2)[:, :, None, None])
                          + lam * np.log(j) * np.eye(2)[:, :, None, None]) / j
            out[basis.tind] = von_mises_plane(stress, part.material).mean(axis=-1)
        return out


#: A pairing met again after a change this many times is a cycle (not the transient of
#: the first iterations, where a contact forms): it is held at the next return.
_CYCLE_VISITS = 2


def _pairing_key(states) -> bytes:
    """The node-to-segment pairings of ``states`` as one hashable value."""
    return b"|".join(b"" if s.pairing is None else s.pairing.tobytes() for s in states)


def _factorise(matrix, options):
    """The sparse LU of a (symmetric) tangent with ``options.linear_solver``'s ordering;
    RuntimeError if it is singular."""
    return spla.splu(matrix.tocsc(), permc_spec=LINEAR_SOLVERS[options.linear_solver],
                     diag_pivot_thresh=0.0, options={"SymmetricMode": True})


def _residual_norms(residual, external, fixed, free) -> tuple[float, float]:
    """``(scale, norm)`` of the convergence test ``norm <= rtol * scale``: the residual on
    the free dofs against the larger of the applied forces and the reactions."""
    scale = max(np.linalg.norm(external), np.linalg.norm(residual[fixed]), 1e-12)
    return scale, float(np.linalg.norm(residual[free]))


def _watch_pairing(states, held, seen, previous, timings, iteration):
    """The cycle rule of the module docstring: count the visits of each pairing (``seen``,
    after a change from ``previous``) and hold the pairing of ``states`` at its
    :data:`_CYCLE_VISITS` + 1-th visit. Returns (held, previous)."""
    if held is not None:
        return held, previous
    key = _pairing_key(states)
    if key != previous:
        seen[key] = seen.get(key, 0) + 1
        if seen[key] > _CYCLE_VISITS:
            held = [state.pairing for state in states]
            timings.held_pairings += 1
            log.debug("iteration %d: the contact pairing cycles; held", iteration)
    return held, key


def _newton(model, u, fixed, free, values, external, options, timings):
    """Newton iterations at one load; returns (u, reactions, iterations, residual, states)."""
    u = u.copy()
    u[fixed] = values
    residual_norm = np.inf
    held, seen, previous = None, {}, None  # the held pairing; visits of each pairing
    for iteration in range(1, options.max_iterations + 1):
        force, stiffness, states = _evaluate(model, u, timings, held)
        start = time.perf_counter()
        held, previous = _watch_pairing(states, held, seen, previous, timings, iteration)
        for state in states:
            force = force + state.residual()
            stiffness = stiffness + state.tangent()
        residual = force - external
        scale, residual_norm = _residual_norms(residual, external, fixed, free)
        timings.assembly += time.perf_counter() - start
        if not np.isfinite(residual_norm):
            return None, None, iteration, residual_norm, None
        if residual_norm <= options.rtol * scale:
            if held is None or model.pairings_hold(u, held):
                return u, force, iteration - 1, residual_norm, states
            log.debug("iteration %d: the held pairing no longer holds; released", iteration)
            held, seen, previous = None, {}, None
        start = time.perf_counter()
        try:
            lu = _factorise(stiffness[free][:, free], options)
        except RuntimeError:  # singular: a body without support
            return None, None, iteration, residual_norm, None
        u[free] -= lu.solve(residual[free])
        timings.factorisation += time.perf_counter() - start
        timings.iterations += 1
        timings.factorisations += 1
        timings.solves += 1
    return None, None, options.max_iterations, residual_norm, None


#: Levenberg-Marquardt: lambda's factor after an accepted trial and after a rejected
#: one, its floor (relative to the diagonal; the last iterations are Newton's), and the
#: most active-set passes of one update.
_LM_SHRINK, _LM_GROW, _LM_FLOOR, _ACTIVE_PASSES = 1.0 / 3.0, 4.0, 1e-10, 8
#: lambda after a rejection from below it
_LM_RESTART = 1e-6
#: A lambda this large (the update a short gradient step) that still fails: the
#: energy is not smooth there (a pairing switch), and the pairing is held.
_LM_STALL = 1.0
#: ... or this many rejected trials in one load step.
_LM_HOLD_AFTER = 2


def _evaluate(model, u, timings, held=None):
    """Internal forces and tangent (contacts apart) and the contact states at ``u``
    (each node on its nearest edge, or on the ``held`` pairings)."""
    start = time.perf_counter()
    with np.errstate(invalid="ignore", divide="ignore"):  # inverted elements: NaN, a failure
        force, stiffness = model.internal(u)
    search = time.perf_counter()
    states = model.contact_states(u, held)
    timings.contact_search += time.perf_counter() - search
    timings.assembly += time.perf_counter() - start
    return force, stiffness, states


def _contact_forces(states):
    return sum((s.residual() for s in states), 0.0)


def _update(stiffness, states, elastic_residual, free, lam, options, timings):
    r"""The damped update of the contacts' piecewise-quadratic model.

    With the gaps linearised, :math:`g + G\,\Delta u`, the contact force of a node is
    :math:`k\langle -(g + G\Delta u)\rangle`: the update solves
    :math:`(K + G_A^T k G_A + \lambda D)\,\Delta u = -(r_\mathrm{el} + G_A^T k g_A)` for
    the set A of nodes whose *predicted* gap is closed, starting from the nodes closed
    now and repeating while A changes (a primal-dual active set; at most
    :data:`_ACTIVE_PASSES` factorisations). A gap that the update closes is then seen
    by the update itself, not only at the next iteration after the bodies have passed
    through each other. Returns (du on the free dofs or None, factorisations).
    """
    masks = [s.gap <= s.margin for s in states]
    du, passes = None, 0
    while passes < _ACTIVE_PASSES:
        passes += 1
        matrix = stiffness
        rhs = elastic_residual.copy()
        for state, mask in zip(states, masks, strict=True):
            k = state.stiffness * mask
            matrix = matrix + state.jacobian.T @ sp.diags(k) @ state.jacobian
            rhs = rhs + state.jacobian.T @ (k * state.gap)
        matrix = matrix[free][:, free].tocsc()
        diagonal = matrix.diagonal()
        diagonal = np.where(diagonal > 0.0, diagonal, diagonal.max())
        start = time.perf_counter()
        try:
            du = -_factorise(matrix + sp.diags(lam * diagonal), options).solve(rhs[free])
        except RuntimeError:  # singular: a body without support
            du = None
        timings.factorisation += time.perf_counter() - start
        timings.iterations += 1
        timings.factorisations += 1
        timings.solves += 1
        if du is None or not np.all(np.isfinite(du)):
            return None, passes
        step = np.zeros(len(rhs))
        step[free] = du
        new = [s.gap + s.jacobian @ step <= 0.0 for s in states]
        if all(np.array_equal(a, b) for a, b in zip(masks, new, strict=True)):
            break
        masks = new
    return du, passes


def _levenberg_marquardt(model, u, fixed, free, values, external, options, timings):
    r"""Damped Newton iterations at one load, on the total potential energy.

    Each trial is the update of :func:`_update` (damping :math:`\lambda D`, D the
    diagonal of the tangent); it is accepted if the energy (:meth:`Model.energy`) falls
    (or, within its round-off, if the residual falls) and no contact gap changes by
    more than ``max_gap_change_mm``; then :math:`\lambda \leftarrow \lambda/3` (down to
    1e-10), else :math:`\lambda \leftarrow 4\lambda` and the trial is repeated. The
    damping bounds the updates of bodies that their contacts do not hold (a free
    translation), and it lives only in the iteration: the converged state solves
    :math:`r_f = 0`, the criterion of :func:`_newton`. Returns as :func:`_newton`
    (iterations: factorisations, rejected trials and active-set passes included).
    """
    u = u.copy()
    u[fixed] = values
    lam = options.damping
    held = None
    force, stiffness, states = _evaluate(model, u, timings)
    merit = model.energy(u, states, external)
    solves, rejected = 0, 0
    while True:
        residual = force + _contact_forces(states) - external
        scale, residual_norm = _residual_norms(residual, external, fixed, free)
        if not np.isfinite(residual_norm):
            return None, None, solves, residual_norm, None
        if residual_norm <= options.rtol * scale:
            if held is None or model.pairings_hold(u, held):
                log.debug("converged: %d factorisations (%d rejected trials)", solves,
                          rejected)
                return u, residual + external, solves, residual_norm, states
            log.debug("the held pairing no longer holds; released")
            held, lam = None, options.damping
            force, stiffness, states = _evaluate(model, u, timings)
            merit = model.energy(u, states, external)
            continue
        while True:
            if solves >= options.max_iterations:
                return None, None, solves, residual_norm, None
            du, passes = _update(stiffness, states, force - external, free, lam, options,
                                 timings)
            solves += passes
            accepted = False
            if du is not None:
                step = np.zeros(model.n_dofs)
                step[free] = du
                change = max((float(np.max(np.abs(s.jacobian @ step))) for s in states
                              if len(s.gap)), default=0.0)
                if change <= options.max_gap_change_mm:
                    trial = u + step
                    t_force, t_stiffness, t_states = _evaluate(model, trial, timings, held)
                    t_merit = model.energy(trial, t_states, external)
                    roundoff = 1e-11 * (abs(merit) + abs(float(external @ trial)) + 1e-300)
                    t_norm = float(np.linalg.norm(
                        (t_force + _contact_forces(t_states) - external)[free]))
                    accepted = np.isfinite(t_merit) and (
                        t_merit < merit or (t_merit <= merit + roundoff
                                            and t_norm < residual_norm))
                    log.debug("  trial: lambda %.1e, %d passes, accepted %s, energy "
                              "%.9e -> %.9e, residual %.3e -> %.3e", lam, passes, accepted,
                              merit, t_merit, residual_norm, t_norm)
            if accepted:
                u, force, stiffness, states, merit = trial, t_force, t_stiffness, t_states, \
                    t_merit
                lam = max(lam * _LM_SHRINK, _LM_FLOOR)
                break
            rejected += 1
            lam = max(lam * _LM_GROW, _LM_RESTART)
            if held is None and (lam > _LM_STALL or rejected >= _LM_HOLD_AFTER):
                # even a short gradient step fails: a node on a master vertex, where the
                # nearest-edge pairing (and the force's direction) jumps; hold it
                held = [state.pairing for state in states]
                timings.held_pairings += 1
                lam = options.damping
                force, stiffness, states = _evaluate(model, u, timings, held)
                merit = model.energy(u, states, external)
                log.debug("the update stalls; the contact pairing is held")
                break


def _condensed(*args, **kwargs):
    """Outer iterations at one load of the condensed method (:mod:`multiscale.fem._condensed`):
    each solves the contact problem of the gaps linearised at the iterate exactly, with
    the one factorisation of ``condensation`` (with friction, the gaps and the slips:
    :mod:`multiscale.fem._condensed_friction`, Tresca iterated to Coulomb). The exact
    gaps, the friction's return mapping, the pairing rules and the criterion are
    :func:`_newton`'s. Returns as :func:`_newton`.

    One BLAS thread: the small dense problems (a few hundred unknowns) and SuperLU's
    solves of many right-hand sides ran 2-20 times slower with two threads on the two
    busy cores."""
    from threadpoolctl import threadpool_limits

    with threadpool_limits(limits=1, user_api="blas"):
        return _condensed_iterations(*args, **kwargs)


#: The condensed method with friction: the fixed point's tolerance on the slip limits,
#: times rtol x scale / sqrt(slave nodes in the problem) (the residual criterion's
#: share of one node, a tenth of it).
_FIXED_POINT_TOLERANCE = 0.1


def _condensed_iterations(model, u, fixed, free, values, external, options, timings,
                          condensation):
    u = u.copy()
    u[fixed] = values
    drive = external[free] - condensation.coupling @ values
    base = condensation.solve(drive)  # the bodies without contacts, floating ones pinned
    drive_modes = condensation.modes.T @ drive
    residual_norm = np.inf
    held, seen, previous = None, {}, None
    frictional = model.frictional
    for iteration in range(1, options.max_iterations + 1):
        force, _, states = _evaluate(model, u, timings, held)
        start = time.perf_counter()
        held, previous = _watch_pairing(states, held, seen, previous, timings, iteration)
        residual = force + _contact_forces(states) - external
        scale, residual_norm = _residual_norms(residual, external, fixed, free)
        if not states:
            jacobian = sp.csr_matrix((0, model.n_dofs))
        else:
            jacobian = sp.vstack([s.jacobian for s in states], format="csr")
        gap = np.concatenate([s.gap for s in states]) if states else np.zeros(0)
        timings.assembly += time.perf_counter() - start
        if not np.isfinite(residual_norm):
            return None, None, iteration, residual_norm, None
        if residual_norm <= options.rtol * scale:
            if held is None or model.pairings_hold(u, held):
                return u, force, iteration - 1, residual_norm, states
            log.debug("iteration %d: the held pairing no longer holds; released", iteration)
            held, seen, previous = None, {}, None
        start = time.perf_counter()
        work = gap < options.working_gap_mm
        columns = timings.condensation
        if frictional:
            solved = small_problem(states, work, free, base, u, condensation, drive_modes,
                                   _FIXED_POINT_TOLERANCE * options.rtol * scale
                                   / np.sqrt(max(int(work.sum()), 1)))
            start += timings.condensation - columns  # counted apart
            timings.contact_problem += time.perf_counter() - start
            if solved is None:
                return None, None, iteration, residual_norm, None
            rows, mu, alpha, fixed_point, passes, settled = solved
            timings.fixed_point_iterations += fixed_point
            log.debug("iteration %d: residual %.3e N, %d of %d slave nodes in the problem, "
                      "%d closed, %d fixed-point iterations%s, %d passes", iteration,
                      residual_norm, int(work.sum()), len(gap),
                      int((mu[: int(work.sum())] > 0).sum()), fixed_point,
                      "" if settled else " (not settled)", passes)
            u[free] = condensation.solve(drive + rows.T @ mu) + condensation.modes @ alpha
            timings.iterations += 1
            continue
        rows = jacobian[work][:, free].tocsr()
        q = gap[work] + rows @ (base - u[free])
        used = np.unique(rows.indices)
        rows_used = rows[:, used]
        flexibility = condensation.flexibility(used)
        start += timings.condensation - columns  # counted apart
        delassus = np.asarray((rows_used @ (rows_used @ flexibility).T).T)
        delassus = 0.5 * (delassus + delassus.T)
        modes = np.asarray((rows @ condensation.modes).todense())
        stiffness = np.concatenate([s.stiffness for s in states] or [np.zeros(0)])[work]
        solved = contact_problem(delassus, stiffness, q, modes, drive_modes,
                                 condensation.amplitudes(u), gap[work] < 0.0)
        timings.contact_problem += time.perf_counter() - start
        if solved is None:
            return None, None, iteration, residual_norm, None
        mu, alpha, passes = solved
        log.debug("iteration %d: residual %.3e N, %d of %d slave nodes in the problem, "
                  "%d closed, %d passes", iteration, residual_norm, int(work.sum()),
                  len(gap), int((mu > 0).sum()), passes)
        u[free] = condensation.solve(drive + rows.T @ mu) + condensation.modes @ alpha
        timings.iterations += 1
    return None, None, options.max_iterations, residual_norm, None


def solve(model: Model, loads, fixed_dofs, prescribed, external,
          options: NewtonOptions | None = None, progress: bool = False,
          timings: Timings | None = None, initial: np.ndarray | None = None,
          start_load: float = 0.0) -> list[StepResult]:
    """Follow ``loads`` with Newton's method.

    Parameters
    ----------
    model : Model
    loads : sequence of float
        The load parameter at each step (a force, a displacement, an angle).
    fixed_dofs : (k,) int
        Dofs with prescribed values.
    prescribed : callable load -> (k,) values of ``fixed_dofs``
    external : callable load -> (n_dofs,) applied forces, N
    options : NewtonOptions
    progress : bool
        Show a tqdm bar.
    timings : Timings, optional
        Filled with the time spent in assembly and factorisation.
    initial : (n_dofs,), optional
        The converged state at ``start_load`` to start from (default: rest, 0).

    Returns
    -------
    list of StepResult, one per load.

    With friction, every converged step (and sub-step of a cutback) commits the
    contacts' slip history (:meth:`Model.commit`): the ramp is the load path. Friction
    runs with plain Newton or the condensed method; the damped iteration refuses it.

    Raises
    ------
    ConvergenceError
        when a load step fails after all cutbacks, naming the step, the load and
        the residual.
    """
    options = NewtonOptions() if options is None else options
    fixed = np.asarray(fixed_dofs, dtype=int)
    free = np.setdiff1d(np.arange(model.n_dofs), fixed)
    timings = Timings() if timings is None else timings
    start = time.perf_counter()
    u = np.zeros(model.n_dofs) if initial is None else np.array(initial, dtype=float)
    previous = float(start_load)
    before = None  # the converged (load, u) before ``previous``
    results = []
    if model.frictional and options.damping > 0.0:
        raise ParameterError("frictional contact needs plain Newton iterations or the "
                             "condensed method, NewtonOptions(method='newton', damping=0) "
                             "or NewtonOptions(method='condensed'): the damped iteration's "
                             "merit is the energy, which friction does not have")
    iterate = _levenberg_marquardt if options.damping > 0.0 else _newton
    if options.method == "condensed":
        condensation = Condensation(model, fixed, free,
                                    lambda matrix: _factorise(matrix, options), timings)
        iterate = partial(_condensed, condensation=condensation)
    steps = list(enumerate(loads, start=1))
    if progress:
        from tqdm import tqdm
        steps = tqdm(steps, desc="load steps", unit="step")
    for index, load in steps:
        targets = [float(load)]
        iterations = 0
        cutbacks = 0
        while targets:
            target = targets[-1]
            start_u = u
            if options.method == "condensed" and before is not None and previous != before[0]:
                # the condensed method starts from the line through the last two states
                start_u = u + (target - previous) / (previous - before[0]) * (u - before[1])
            trial, reactions, its, residual, states = iterate(
                model, start_u, fixed, free, prescribed(target), external(target), options,
                timings)
            iterations += its
            if trial is None:
                cutbacks += 1
                if cutbacks > options.max_cutbacks or not np.isfinite(previous):
                    raise ConvergenceError(
                        f"Newton's method did not converge at load step {index} of "
                        f"{len(loads)} (load {load:g}, sub-step {target:g}): residual "
                        f"{residual:.3e} N after {its} iterations and {cutbacks - 1} "
                        "cutbacks; use smaller load steps, a finer mesh or a smaller penalty")
                targets.append(0.5 * (previous + target))
                log.debug("load step %d: cutback to %g", index, targets[-1])
                continue
            before = (previous, u)
            u, previous = trial, target
            model.commit(states, u)
            targets.pop()
        log.debug("load step %d (load %g): %d iterations, residual %.2e", index, load,
                  iterations, residual)
        results.append(StepResult(float(load), u.copy(), reactions, iterations, residual,
                                  states))
    timings.total += time.perf_counter() - start
    return results
