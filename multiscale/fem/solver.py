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

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from skfem import Basis, ElementTriP1, ElementVector, asm

from multiscale.errors import ConvergenceError, ParameterError
from multiscale.fem.elasticity import (
    linear_elasticity,
    neo_hookean,
    stress_small_strain,
    von_mises_plane,
)

__all__ = ["LAWS", "LINEAR_SOLVERS", "NewtonOptions", "Part", "Model", "StepResult", "Timings",
           "solve"]

log = logging.getLogger(__name__)

#: Constitutive laws of a part.
LAWS = ("linear", "neo-hookean")
#: Sparse direct solvers of the Newton updates: SuperLU with a column ordering
#: (``permc_spec``), in symmetric mode (the tangent is symmetric).
LINEAR_SOLVERS = {"superlu-mmd": "MMD_AT_PLUS_A", "superlu-colamd": "COLAMD",
                  "superlu-mmd-ata": "MMD_ATA"}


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
    ``linear_solver``: one of :data:`LINEAR_SOLVERS`.
    """

    rtol: float = 1e-6
    max_iterations: int = 30
    max_cutbacks: int = 4
    linear_solver: str = "superlu-mmd"

    def __post_init__(self):
        if self.linear_solver not in LINEAR_SOLVERS:
            raise ParameterError(f"linear_solver must be one of {', '.join(LINEAR_SOLVERS)}, "
                                 f"got {self.linear_solver!r}")


@dataclass
class Timings:
    """Wall-clock seconds spent in the parts of the Newton iterations.

    ``assembly`` includes ``contact_search`` (the contacts' pairing, gaps and
    linearisation); ``factorisation`` includes the triangular solves.
    """

    assembly: float = 0.0
    contact_search: float = 0.0
    factorisation: float = 0.0
    iterations: int = 0
    total: float = 0.0
    #: load steps (or cutbacks) in which a cycling contact pairing was held
    held_pairings: int = 0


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


def _newton(model, u, fixed, free, values, external, options, timings):
    """Newton iterations at one load; returns (u, reactions, iterations, residual, states)."""
    u = u.copy()
    u[fixed] = values
    residual_norm = np.inf
    held, seen, previous = None, {}, None  # the held pairing; visits of each pairing
    for iteration in range(1, options.max_iterations + 1):
        start = time.perf_counter()
        with np.errstate(invalid="ignore", divide="ignore"):  # inverted elements: NaN, a failure
            force, stiffness = model.internal(u)
        search = time.perf_counter()
        states = model.contact_states(u, held)
        timings.contact_search += time.perf_counter() - search
        if held is None:
            key = _pairing_key(states)
            if key != previous:
                seen[key] = seen.get(key, 0) + 1
                if seen[key] > _CYCLE_VISITS:
                    held = [state.pairing for state in states]
                    timings.held_pairings += 1
                    log.debug("iteration %d: the contact pairing cycles; held", iteration)
            previous = key
        for state in states:
            force = force + state.residual()
            stiffness = stiffness + state.tangent()
        residual = force - external
        scale = max(np.linalg.norm(external), np.linalg.norm(residual[fixed]), 1e-12)
        residual_norm = float(np.linalg.norm(residual[free]))
        timings.assembly += time.perf_counter() - start
        if not np.isfinite(residual_norm):
            return None, None, iteration, residual_norm, None
        if residual_norm <= options.rtol * scale:
            if held is None or model.pairings_hold(u, held):
                return u, force, iteration - 1, residual_norm, states
            log.debug("iteration %d: the held pairing no longer holds; released", iteration)
            held, seen, previous = None, {}, None
        start = time.perf_counter()
        matrix = stiffness[free][:, free].tocsc()
        try:
            lu = spla.splu(matrix, permc_spec=LINEAR_SOLVERS[options.linear_solver],
                           diag_pivot_thresh=0.0, options={"SymmetricMode": True})
        except RuntimeError:  # singular: a body without support
            return None, None, iteration, residual_norm, None
        u[free] -= lu.solve(residual[free])
        timings.factorisation += time.perf_counter() - start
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
    results = []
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
            trial, reactions, its, residual, states = _newton(
                model, u, fixed, free, prescribed(target), external(target), options, timings)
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
            u, previous = trial, target
            targets.pop()
        log.debug("load step %d (load %g): %d iterations, residual %.2e", index, load,
                  iterations, residual)
        results.append(StepResult(float(load), u.copy(), reactions, iterations, residual,
                                  states))
    timings.total += time.perf_counter() - start
    return results
