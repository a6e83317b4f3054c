r"""Contact condensed onto the contact nodes: one factorisation per ramp (issue 14).

With linear elasticity the bodies' stiffness K does not change along a ramp; only the
contacts are nonlinear. At an iterate :math:`u_k` the gaps are linearised as in every
Newton iteration, :math:`\hat g(u) = g(u_k) + G_k (u - u_k)` (the pairing and the
normals of :math:`u_k`), and the contact problem of that linearisation,

.. math:: \min_u\ \tfrac12 u^T K u - f^T u + \sum_i \tfrac12 k_i \langle -\hat g_i(u)\rangle^2,

is solved exactly in the contact forces :math:`\mu` and the rigid translations
:math:`\alpha` of the bodies that only contacts hold (the disks),

.. math:: u = \tilde K^{-1}(f + G^T\mu) + R\,\alpha, \qquad R^T (f + G^T \mu) = 0,

where :math:`\tilde K` is K with each floating body pinned at one node (any solution
of :math:`K u = b` for :math:`R^T b = 0`), R the bodies' rigid modes. The gaps are then
:math:`\hat g = q + W\mu + B\alpha` with the Delassus operator
:math:`W = G \tilde K^{-1} G^T` and :math:`B = G R`: a small dense problem (the slave
nodes near contact), solved by a semismooth Newton (primal-dual active set) iteration
with a line search on the energy, finite and exact. :math:`W` comes from the
flexibility :math:`\tilde K^{-1}` on the contact nodes' dofs, computed column by column
from the one factorisation as the pairings need them, so a new pairing or new normals
cost no factorisation. The outer iteration re-evaluates the exact gaps, pairings and
residual at :math:`u_{k+1}` (the criterion and the pairing rules of
:func:`multiscale.fem.solver._newton`); its fixed point solves the same discrete
problem, :math:`r(u) = 0`.

Slave nodes whose gap exceeds ``working_gap_mm`` are left out of the small problem
(their force is zero); one that closes all the same enters at the next iteration, and
the criterion is on the full residual.

With Coulomb friction the small problem has a second row per frictional slave node, its
linearised slip, and is solved by a Tresca-to-Coulomb fixed point
(:mod:`multiscale.fem._condensed_friction`, which uses :func:`_kkt`); without friction
the functions here run as they did before friction (:func:`contact_problem`).

The rigid modes R: each connected part's translations and rotation about its centre
that move no prescribed dof and that K does not resist, and, for a part that prescribed
dofs hold in part, the combinations of them that leave those dofs in place (a block
whose top face's x is held turns about a point of that face): without them K~ would
be singular.
"""

from __future__ import annotations

import logging
import time

import numpy as np
import scipy.linalg as la
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components

from multiscale.errors import ParameterError

log = logging.getLogger(__name__)

#: Columns of the flexibility computed per batch of triangular solves (32-128 solve
#: fastest per column, 1.4-3.5 times faster than one at a time).
_BATCH = 64
#: A rigid rotation whose force K v is below this (relative to the diagonal) is a mode.
_NULL_TOL = 1e-9
#: Most iterations of the small problem, and Armijo's constant.
_LCP_ITERATIONS, _ARMIJO = 100, 1e-4


def rigid_modes(model, fixed):
    """The floating bodies' rigid modes and an anchor dof for each.

    A rigid translation or rotation of a connected part of the mesh that moves no
    prescribed dof and that K does not resist (the disks' rotation constraint resists
    their rotation) is a mode; so is an extra unknown (a rigid plate) without stiffness.
    Returns ``(modes (n_dofs, r) sparse, anchors (r,) dofs)``, the anchors chosen so
    that ``modes[anchors]`` is invertible.
    """
    mesh = model.mesh
    t = mesh.t
    graph = sp.coo_matrix((np.ones(3 * t.shape[1]), (t.ravel(), np.roll(t, 1, axis=0).ravel())),
                          shape=(mesh.nvertices, mesh.nvertices))
    n_parts, label = connected_components(graph, directed=False)
    held = np.zeros(model.n_dofs, dtype=bool)
    held[fixed] = True
    stiffness = model._linear
    scale = np.abs(stiffness.diagonal()).max()
    vectors, anchors = [], []
    for part in range(n_parts):
        nodes = np.flatnonzero(label == part)
        x = model.points[nodes]
        centre = x.mean(axis=0)
        dofs = model.nodal_dofs[:, nodes]
        order = np.argsort(np.linalg.norm(x - centre, axis=1))
        candidates = []
        for c in (0, 1):
            v = np.zeros(model.n_dofs)
            v[dofs[c]] = 1.0
            candidates.append((v, dofs[c, order]))  # anchor: the free dof nearest the centre
        v = np.zeros(model.n_dofs)
        v[dofs[0]] = -(x[:, 1] - centre[1])
        v[dofs[1]] = x[:, 0] - centre[0]
        candidates.append((v, dofs[0, np.argsort(-np.abs(x[:, 1] - x[order[0], 1]))]))
        found = len(vectors)
        for v, ranked in candidates:
            if held[v != 0.0].any() or np.linalg.norm(stiffness @ v) > (
                    _NULL_TOL * scale * np.linalg.norm(v)):
                continue
            vectors.append(v)
            anchors.append(ranked[~held[ranked]][0])
        if held[dofs].any():
            _held_part_modes(candidates, vectors[found:], anchors, vectors, held, stiffness,
                             scale)
    for dof in range(model.n_u, model.n_dofs):  # extra unknowns
        if not held[dof] and stiffness[:, dof].count_nonzero() == 0:
            v = np.zeros(model.n_dofs)
            v[dof] = 1.0
            vectors.append(v)
            anchors.append(dof)
    if not vectors:
        return sp.csr_matrix((model.n_dofs, 0)), np.zeros(0, dtype=int)
    return sp.csr_matrix(np.column_stack(vectors)), np.array(anchors)


def _held_part_modes(candidates, accepted, anchors, vectors, held, stiffness, scale):
    """The rigid motions of a part that some prescribed dofs hold, beyond the candidates
    that move none of them (``accepted``): the combinations of the translations and the
    rotation about the centre that leave every held dof in place (a block whose top
    face's x is held turns freely about a point of that face), appended to ``vectors``
    and ``anchors`` in place (each anchored at its largest free dof that keeps the
    anchors' matrix invertible)."""
    basis = np.column_stack([v for v, _ in candidates])  # (n_dofs, 3)
    rows = basis[held]
    _, sigma, vt = np.linalg.svd(rows, full_matrices=True)
    rank = int(np.sum(sigma > 1e-12 * max(sigma.max(initial=0.0), 1e-300)))
    null = vt[rank:].T  # (3, d) combinations that leave the held dofs in place
    if null.shape[1] <= len(accepted):
        return
    motions = basis @ null
    if accepted:  # keep only what the accepted candidates do not span
        span = np.column_stack(accepted)
        motions = motions - span @ np.linalg.lstsq(span, motions, rcond=None)[0]
    u_, sigma, _ = np.linalg.svd(motions, full_matrices=False)
    for v in u_[:, sigma > 1e-9 * max(sigma.max(initial=0.0), 1e-300)].T:
        v = np.where(held, 0.0, v)
        if np.linalg.norm(stiffness @ v) > _NULL_TOL * scale * np.linalg.norm(v):
            continue
        for anchor in np.argsort(-np.abs(v)):
            if held[anchor] or anchor in anchors:
                continue
            trial = np.column_stack(vectors + [v])[anchors + [anchor]]
            if abs(np.linalg.det(trial)) > 1e-9 * np.prod(np.abs(trial).max(axis=0)):
                vectors.append(v)
                anchors.append(int(anchor))
                break


def _contact_dofs(model) -> np.ndarray:
    """Every dof a contact's gaps may depend on: its slave nodes', its master nodes' (node
    to segment) and its plate's (node to plate)."""
    out = []
    for contact in model.contacts:
        nodes = [contact.nodes]
        if hasattr(contact, "master"):
            nodes.append(np.unique(contact.master))
        out.append(model.node_dofs(np.concatenate(nodes)))
        if hasattr(contact, "plate_dof"):
            out.append([contact.plate_dof])
    return np.unique(np.concatenate(out)) if out else np.zeros(0, dtype=int)


class Condensation:
    """K's one factorisation for a set of prescribed dofs, the floating bodies' modes and
    the flexibility columns on the contact nodes (computed as needed).

    K (floating bodies pinned) is block diagonal, one block per body (the contacts are
    the only coupling): each body is factorised on its own, and a flexibility column is
    a solve with its body's factors only (a disk's: a few thousand unknowns).

    Parameters
    ----------
    model : multiscale.fem.solver.Model
        Linear parts only.
    fixed, free : (k,), (n_free,) int dofs
    factorise : callable matrix -> LU (``solver._factorise`` with the options bound)
    timings : Timings
    """

    def __init__(self, model, fixed, free, factorise, timings):
        if model.nonlinear:
            raise ParameterError("the condensed contact solver needs linear parts (the "
                                 "bodies' stiffness constant); use method='newton'")
        self.model, self.fixed, self.free = model, fixed, free
        self.timings = timings
        modes, anchors = rigid_modes(model, fixed)
        position = np.full(model.n_dofs, -1)
        position[free] = np.arange(len(free))
        self.modes = modes[free].tocsc()  # (n_free, r)
        stiffness = model._linear[free][:, free].tocsc()
        self.coupling = model._linear[free][:, fixed].tocsc()
        scale = np.abs(stiffness.diagonal()).mean()
        pin = sp.csc_matrix((np.full(len(anchors), scale), (position[anchors],
                                                               position[anchors])),
                            shape=stiffness.shape)
        pinned = (stiffness + pin).tocsc()
        n_blocks, self.block_of = connected_components(pinned, directed=False)
        self.blocks = [np.flatnonzero(self.block_of == b) for b in range(n_blocks)]
        self.local = np.zeros(len(free), dtype=int)
        start = time.perf_counter()
        self.lus = []
        for block in self.blocks:
            self.local[block] = np.arange(len(block))
            try:
                self.lus.append(factorise(pinned[block][:, block]))
            except RuntimeError as exc:
                raise ParameterError("the bodies' stiffness with the floating bodies pinned "
                                     "is singular: a body is neither held nor floating free "
                                     f"({exc})") from exc
            timings.factorisations += 1
        timings.factorisation += time.perf_counter() - start
        log.debug("condensation: %d free dofs in %d bodies, %d rigid modes", len(free),
                  n_blocks, len(anchors))
        # the contact nodes' free dofs: the rows kept of every flexibility column
        interface = position[_contact_dofs(model)]
        self.interface = np.sort(interface[interface >= 0])
        self.row_of = np.full(len(free), -1)
        self.row_of[self.interface] = np.arange(len(self.interface))
        self.column_of = np.full(len(free), -1)
        self.columns = np.zeros((len(self.interface), 0))
        self._count = 0
        self.anchors = anchors
        self._at_anchors = np.linalg.inv(modes[anchors].toarray()) if len(anchors) else None

    def amplitudes(self, u: np.ndarray) -> np.ndarray:
        """The rigid modes' amplitudes of a state ``u`` (n_dofs,) written as
        K~^{-1} b + R alpha (the first part is zero at the anchors)."""
        if self._at_anchors is None:
            return np.zeros(0)
        return self._at_anchors @ u[self.anchors]

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        """K~^{-1} rhs on the free dofs (one BLAS thread: SuperLU's solves of many
        right-hand sides call BLAS, and two threads on two busy cores were 5-20 times
        slower than one)."""
        from threadpoolctl import threadpool_limits

        start = time.perf_counter()
        out = np.empty_like(rhs)
        with threadpool_limits(limits=1, user_api="blas"):
            for block, lu in zip(self.blocks, self.lus, strict=True):
                out[block] = lu.solve(rhs[block])
        self.timings.factorisation += time.perf_counter() - start
        self.timings.solves += 1 if rhs.ndim == 1 else rhs.shape[1]
        return out

    def flexibility(self, dofs: np.ndarray) -> np.ndarray:
        """K~^{-1}[dofs, dofs] (free-dof indices, all of the interface), dense."""
        missing = dofs[self.column_of[dofs] < 0]
        if len(missing):
            start = time.perf_counter()
            need = self._count + len(missing)
            if need > self.columns.shape[1]:
                grown = np.zeros((len(self.interface), max(need, 2 * self.columns.shape[1])))
                grown[:, : self._count] = self.columns[:, : self._count]
                self.columns = grown
            from threadpoolctl import threadpool_limits

            owner = self.block_of[self.interface]
            for b in np.unique(self.block_of[missing]):
                rows = np.flatnonzero(owner == b)  # the interface's rows in body b
                todo = missing[self.block_of[missing] == b]
                for first in range(0, len(todo), _BATCH):
                    batch = todo[first: first + _BATCH]
                    unit = np.zeros((len(self.blocks[b]), len(batch)))
                    unit[self.local[batch], np.arange(len(batch))] = 1.0
                    with threadpool_limits(limits=1, user_api="blas"):
                        solved = self.lus[b].solve(unit)
                    slots = np.arange(self._count, self._count + len(batch))
                    self.columns[np.ix_(rows, slots)] = solved[self.local[self.interface[rows]]]
                    self.column_of[batch] = slots
                    self._count += len(batch)
                    self.timings.solves += len(batch)
            elapsed = time.perf_counter() - start
            self.timings.condensation += elapsed
            self.timings.factorisation += elapsed
        return self.columns[np.ix_(self.row_of[dofs], self.column_of[dofs])]


def _kkt(w, compliance, q, b, e, active, alpha_ref):
    r"""The minimiser of the quadratic piece with the nodes ``active`` closed:
    :math:`(W_{AA} + C_A)\mu_A + B_A\alpha = -q_A`, :math:`B_A^T\mu_A = -e`, the other
    forces zero; a rigid mode that no closed node holds keeps ``alpha_ref``.

    Returns ``(mu, alpha, None)``, or ``(None, None, d)`` if a load drives modes that no
    closed node holds (the piece has no minimum): d, the modes' motion under it."""
    mu = np.zeros(len(q))
    if active.any():
        h = w[np.ix_(active, active)] + np.diag(compliance[active])
        factor = la.cho_factor(h)
        hq = la.cho_solve(factor, q[active])
        hb = la.cho_solve(factor, b[active])
        s = b[active].T @ hb
    else:
        hq, hb, s = np.zeros(0), np.zeros((0, len(e))), np.zeros((len(e), len(e)))
    values, vectors = np.linalg.eigh(s)
    free = vectors[:, values <= 1e-10 * max(values.max(initial=0.0), 1e-300)]
    drive = free @ (free.T @ e)
    if np.linalg.norm(drive) > 1e-9 * max(np.linalg.norm(e), 1e-300):
        return None, None, drive
    rhs = e - b[active].T @ hq - s @ alpha_ref
    alpha = alpha_ref + np.linalg.pinv(s, rcond=1e-10, hermitian=True) @ rhs
    mu[active] = -(hq + hb @ alpha)
    return mu, alpha, None


def _piece(w, compliance, q, b, e, active, alpha_ref, gap):
    """:func:`_kkt` of ``active``, closed further, while a load drives modes that no closed
    node holds, by the node their motion closes first (its current ``gap``); None if
    none would."""
    active = active.copy()
    for _ in range(len(q) + 1):
        mu, alpha, drive = _kkt(w, compliance, q, b, e, active, alpha_ref)
        if drive is None:
            return active, mu, alpha
        closing = b @ drive
        closing = ~active & (closing < 0.0)
        if not closing.any():
            return None
        ratio = np.where(closing, np.maximum(gap, 0.0) / np.maximum(-(b @ drive), 1e-300),
                         np.inf)
        active[int(np.argmin(ratio))] = True
    return None


def _energy(w, k, q, b, e, mu, alpha):
    r"""The energy of the linearised problem, constants apart, on the equilibrated
    states: :math:`\tfrac12\mu^TW\mu + \sum\tfrac12 k\langle-\hat g\rangle^2 - e^T\alpha`;
    and the gap."""
    gap = q + w @ mu + b @ alpha
    closed = np.minimum(gap, 0.0)
    return 0.5 * mu @ (w @ mu) + 0.5 * k @ closed ** 2 - e @ alpha, gap


def contact_problem(w, k, q, b, e, alpha_ref, active):
    r"""The forces :math:`\mu \ge 0` and modes' amplitudes :math:`\alpha` of the
    linearised contact problem (module docstring): semismooth Newton on
    :math:`\mu = k\langle -(q + W\mu + B\alpha)\rangle` with the equilibrium of every
    floating body, from the closed set ``active``; each step the minimiser of the
    quadratic piece of the current closed set, shortened (Armijo) if the energy does not
    fall. Returns (mu, alpha, iterations) or None if it does not settle."""
    compliance = 1.0 / k
    piece = _piece(w, compliance, q, b, e, active, alpha_ref, q + b @ alpha_ref)
    if piece is None:
        return None
    active, mu, alpha = piece
    value, gap = _energy(w, k, q, b, e, mu, alpha)
    full = True  # the iterate is the minimiser of the piece ``active``
    for iteration in range(1, _LCP_ITERATIONS + 1):
        closed = gap < 0.0
        if full and np.array_equal(closed, active):
            return mu, alpha, iteration
        piece = _piece(w, compliance, q, b, e, closed, alpha, gap)
        if piece is None:
            return None
        active, target_mu, target_alpha = piece
        d_mu, d_alpha = target_mu - mu, target_alpha - alpha
        force = k * np.maximum(-gap, 0.0)
        slope = d_mu @ (w @ (mu - force)) - d_alpha @ (b.T @ force + e)
        step, full = 1.0, True
        while True:
            t_value, t_gap = _energy(w, k, q, b, e, mu + step * d_mu, alpha + step * d_alpha)
            if t_value <= value + _ARMIJO * step * min(slope, 0.0) or step < 1e-12:
                break
            step, full = 0.5 * step, False
        mu, alpha = mu + step * d_mu, alpha + step * d_alpha
        value, gap = t_value, t_gap
        if step < 1.0:
            log.debug("  contact problem: step %.3g", step)
    return None
