r"""Coulomb penalty friction in the condensed contact method (:mod:`multiscale.fem._condensed`).

The small problem of the frictionless method has one row per slave node, its
linearised gap. With friction (:mod:`multiscale.fem.contact`, "Coulomb penalty
friction") each frictional slave node adds a second row, its linearised slip since
the last converged state, :math:`\hat s = T_k (u - u_n)` (the tangent and the
projection of the iterate :math:`u_k`, as the contact module measures it). The rows
are stacked, :math:`H = [G; T]`, the multipliers :math:`z = (\mu, \nu)` act on the
bodies as :math:`H^T z` (:math:`\nu = -f`, the tangential force on the master
side), and

.. math:: u = \tilde K^{-1}(f + H^T z) + R\,\alpha,\qquad
   y = (\hat g, \hat s) = q + W z + B\alpha,\qquad W = H\tilde K^{-1}H^T .

**Tresca, then Coulomb.** With a fixed slip limit :math:`L_i` per node the
tangential law :math:`f = \mathrm{clip}(f_n + k_t\hat s, -L, L)` is the derivative
of a convex C1 piecewise-quadratic potential of the slip,

.. math:: \psi_t(s) = \begin{cases} x^2/(2k_t) & |x| \le L \\
   (L|x| - L^2/2)/k_t & \text{otherwise}\end{cases}, \qquad x = f_n + k_t s,

just as the normal force :math:`k\langle-g\rangle` is that of
:math:`\psi_n(g) = \tfrac k2\langle -g\rangle^2`: the linearised problem with
friction of given limits (Tresca) is the minimum of the convex energy

.. math:: \Pi(z, \alpha) = \tfrac12 z^TWz + \sum \psi_n(\hat g) + \sum\psi_t(\hat s)
   - e^T\alpha

over the equilibrated :math:`(z, \alpha)` (:math:`B^Tz = -e`), and the frictionless
method's semismooth Newton iteration (primal-dual active set with an energy line
search) carries over: a *piece* fixes each normal row closed (unknown, compliance
1/k) or open (:math:`\mu = 0`) and each tangential row sticking (unknown,
compliance :math:`1/k_t`, right-hand side shifted by the history: :math:`\hat s =
-f_n/k_t - \nu/k_t`) or sliding (:math:`\nu = \mp L`, moved to the right-hand
side); a node with :math:`L = 0` (open, or not yet loaded) carries no friction. The
piece's minimiser is the answer when its own rows fall in its piece.

Coulomb's limit :math:`L_i = \mu F_{N,i}` is reached by the classical fixed point
(Panagiotopoulos 1975; Wriggers 2006, section 6.4): Tresca with the normal forces
of the previous solve, until the limits change by less than a tolerance. Its fixed
point is the linearised Coulomb problem, and the outer iteration's fixed point, the
state whose re-linearised problem returns it, satisfies the contact module's
:func:`~multiscale.fem.contact.coulomb_return` node by node: the criterion on the
full residual is that of plain Newton.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np

from multiscale.fem._condensed import _kkt

log = logging.getLogger(__name__)

#: Most semismooth Newton iterations of one Tresca problem, Armijo's constant, and
#: the energy's round-off (relative): a trial within it of the current energy is not
#: a rise (the last steps change the energy by less than its rounding).
_ITERATIONS, _ARMIJO, _ROUNDOFF = 100, 1e-4, 1e-13
#: Most Tresca-to-Coulomb fixed-point iterations per small problem.
_FIXED_POINT = 60


@dataclass(frozen=True, eq=False)
class FrictionRows:
    """The rows of the small problem: ``n`` normal rows, then ``m`` tangential rows.

    Attributes
    ----------
    n_normal : int
    pair : (m,) int
        The normal row (slave node) of each tangential row.
    friction : (m,) Coulomb's mu of each tangential row.
    history : (m,) committed tangential forces f_n, N.
    """

    n_normal: int
    pair: np.ndarray
    friction: np.ndarray
    history: np.ndarray

    @property
    def normal(self) -> slice:
        return slice(0, self.n_normal)

    @property
    def tangential(self) -> slice:
        return slice(self.n_normal, None)


def _trial(rows, k, y):
    """The tangential trial forces x = f_n + k_t s of the rows' values ``y``."""
    return rows.history + k[rows.tangential] * y[rows.tangential]


def pieces(rows, k, y, limit) -> np.ndarray:
    """The piece of every row at values ``y``: normal 1 closed (y < 0) / 0 open;
    tangential 0 stick (|x| <= L, L > 0), +-1 slide along sign x, 2 no friction (L = 0)."""
    out = np.zeros(len(y), dtype=np.int8)
    out[rows.normal] = y[rows.normal] < 0.0
    x = _trial(rows, k, y)
    out[rows.tangential] = np.where(limit <= 0.0, 2,
                                    np.where(np.abs(x) <= limit, 0, np.sign(x)))
    return out


def forces(rows, k, y, limit) -> np.ndarray:
    """The multipliers z of the law at values ``y``: mu = k<-g>, nu = -clip(x, -L, L)."""
    z = np.empty(len(y))
    z[rows.normal] = k[rows.normal] * np.maximum(-y[rows.normal], 0.0)
    z[rows.tangential] = -np.clip(_trial(rows, k, y), -limit, limit)
    return z


def _potential(rows, k, y, limit) -> float:
    """sum psi_n(g) + sum psi_t(s) (module docstring), N mm."""
    normal = 0.5 * float(k[rows.normal] @ np.minimum(y[rows.normal], 0.0) ** 2)
    x, k_t = np.abs(_trial(rows, k, y)), k[rows.tangential]
    inside = x <= limit
    tangential = np.where(inside, 0.5 * x ** 2, limit * x - 0.5 * limit ** 2) / k_t
    return normal + float(tangential.sum())


def _energy(w, k, q, b, e, z, alpha, rows, limit):
    """The energy of the linearised problem on the equilibrated states, its round-off
    scale, and the rows' values y."""
    y = q + w @ z + b @ alpha
    parts = (0.5 * float(z @ (w @ z)), _potential(rows, k, y, limit), float(e @ alpha))
    return parts[0] + parts[1] - parts[2], sum(abs(p) for p in parts), y


def _minimiser(w, k, q, b, e, piece, rows, limit, alpha_ref, y):
    """The minimiser of the quadratic piece ``piece`` (closed further, while a load
    drives rigid modes that nothing holds, by the normal row that their motion closes
    first, as :func:`multiscale.fem._condensed._piece`, or if none closes by sticking the
    sliding rows that it slips): ``(piece, z, alpha)`` or None."""
    piece = piece.copy()
    n = rows.n_normal
    offset = np.zeros(len(q))
    offset[rows.tangential] = -rows.history / k[rows.tangential]  # stick: s = -(f_n + nu)/k_t
    for _ in range(len(q) + 1):
        unknown = np.zeros(len(q), dtype=bool)
        unknown[rows.normal] = piece[rows.normal] == 1
        unknown[rows.tangential] = piece[rows.tangential] == 0
        fixed = np.zeros(len(q))
        slide = piece[rows.tangential]
        fixed[rows.tangential] = np.where(np.abs(slide) == 1, -limit * slide, 0.0)
        q_eff = q - offset + w @ fixed
        e_eff = e + b.T @ fixed
        z, alpha, drive = _kkt(w, 1.0 / k, q_eff, b, e_eff, unknown, alpha_ref)
        if drive is None:
            return piece, z + fixed, alpha
        motion = b @ drive
        closing = (piece[:n] == 0) & (motion[:n] < 0.0)
        if not closing.any():
            # no node closes: the sliding nodes that the motion slips stick instead (the
            # friction alone holds the mode: a block pushed sideways)
            slipping = np.zeros(len(q), dtype=bool)
            slipping[rows.tangential] = (np.abs(piece[rows.tangential]) == 1) & (
                np.abs(motion[rows.tangential]) > 0.0)
            if not slipping.any():
                log.debug("  Tresca problem: a load drives rigid modes that nothing holds")
                return None
            piece[slipping] = 0
            continue
        ratio = np.where(closing, np.maximum(y[:n], 0.0) / np.maximum(-(b @ drive)[:n], 1e-300),
                         np.inf)
        piece[int(np.argmin(ratio))] = 1
    return None


def tresca_problem(w, k, q, b, e, alpha_ref, rows, limit, piece, tolerance_n):
    r"""The minimum of the linearised problem with the slip limits ``limit`` (m,) fixed:
    semismooth Newton from ``piece`` (as :func:`pieces`), each step to the minimiser of
    the current piece, shortened (Armijo) if the energy does not fall. The answer is a
    minimiser whose rows fall in its own piece, or an iterate whose multipliers are
    those of the law at its rows' values to ``tolerance_n`` (N; then the energy's
    gradient, ``W (z - law)`` and ``B^T (z - law)``, is as small: a node on the edge
    of its piece, where the pieces on both sides have their minimisers on the other
    side, is met this way). Returns ``(z, alpha, y, iterations)`` or None."""
    solved = _minimiser(w, k, q, b, e, piece, rows, limit, alpha_ref, q + b @ alpha_ref)
    if solved is None:
        return None
    piece, z, alpha = solved
    value, roundoff, y = _energy(w, k, q, b, e, z, alpha, rows, limit)
    full = True  # the iterate is the minimiser of ``piece``
    for iteration in range(1, _ITERATIONS + 1):
        now = pieces(rows, k, y, limit)
        if (full and np.array_equal(now, piece)) or (
                np.max(np.abs(z - forces(rows, k, y, limit)), initial=0.0) <= tolerance_n):
            return z, alpha, y, iteration
        # a node that slid one way and now slides the other passes through its stick
        # zone (2 L / k_t wide: a penalty's width), where the answer lies: stick it
        flip = np.zeros(len(now), dtype=bool)
        flip[rows.tangential] = (np.abs(piece[rows.tangential]) == 1) & (
            now[rows.tangential] == -piece[rows.tangential])
        now[flip] = 0
        solved = _minimiser(w, k, q, b, e, now, rows, limit, alpha, y)
        if solved is None:
            return None
        piece, target_z, target_alpha = solved
        d_z, d_alpha = target_z - z, target_alpha - alpha
        force = forces(rows, k, y, limit)
        slope = d_z @ (w @ (z - force)) - d_alpha @ (b.T @ force + e)
        step, full = 1.0, True
        while True:
            t_value, t_roundoff, t_y = _energy(w, k, q, b, e, z + step * d_z,
                                               alpha + step * d_alpha, rows, limit)
            tolerance = _ROUNDOFF * max(roundoff, t_roundoff)
            if t_value <= value + _ARMIJO * step * min(slope, 0.0) + tolerance \
                    or step < 1e-12:
                break
            step, full = 0.5 * step, False
        z, alpha = z + step * d_z, alpha + step * d_alpha
        value, roundoff, y = t_value, t_roundoff, t_y
        if step < 1.0:
            log.debug("  Tresca problem: step %.3g", step)
    log.debug("  Tresca problem: no answer after %d iterations", _ITERATIONS)
    return None


def coulomb_problem(w, k, q, b, e, alpha_ref, rows, limit, piece, tolerance_n,
                    max_fixed_point=_FIXED_POINT):
    r"""The linearised Coulomb problem by the Tresca fixed point :math:`L = \mu F_N`
    (module docstring), from the limits ``limit`` (m,) and the ``piece`` of the iterate,
    until the limits change by at most ``tolerance_n`` (N).

    Returns ``(z, alpha, fixed-point iterations, semismooth Newton iterations,
    settled)`` (``settled``: the limits converged within ``max_fixed_point``; if not,
    the last Tresca answer), or None if a Tresca problem does not settle."""
    passes = 0
    for iteration in range(1, max_fixed_point + 1):
        solved = tresca_problem(w, k, q, b, e, alpha_ref, rows, limit, piece,
                                tolerance_n)
        if solved is None:
            return None
        z, alpha, y, its = solved
        passes += its
        new = rows.friction * z[rows.normal][rows.pair]
        change = float(np.max(np.abs(new - limit), initial=0.0))
        limit, piece, alpha_ref = new, pieces(rows, k, y, new), alpha
        if change <= tolerance_n:
            return z, alpha, iteration, passes, True
    return z, alpha, max_fixed_point, passes, False


def _joined(parts) -> np.ndarray:
    return np.concatenate(parts) if parts else np.zeros(0)


def small_problem(states, work, free, base, u, condensation, drive_modes, tolerance_n):
    """The outer iteration's small problem with friction, at the iterate ``u``.

    Parameters
    ----------
    states : list of ContactState at ``u`` (each contact, frictional or not)
    work : (n_slave,) bool, the slave nodes in the problem (all contacts concatenated)
    free : (n_free,) int
    base : (n_free,) the bodies without contacts, K~^{-1} (f - K_fp u_p)
    u : (n_dofs,) the iterate
    condensation : Condensation
    drive_modes : (r,) the load on the rigid modes
    tolerance_n : float, the fixed point's tolerance on the limits, N

    Returns
    -------
    ``(rows (n + m, n_free) sparse, z, alpha, fixed-point iterations, semismooth Newton
    iterations, settled)``, or None if a Tresca problem does not settle.
    """
    import scipy.sparse as sp

    gap = np.concatenate([s.gap for s in states])
    position = np.cumsum(work) - 1  # each working slave node's normal row
    normal = sp.vstack([s.jacobian for s in states], format="csr")[work]
    tangential, slip, k_t, history, friction, pair, limit = [], [], [], [], [], [], []
    start = 0
    for state in states:
        count = len(state.gap)
        mask = work[start: start + count]
        if state.tangential_jacobian is not None and mask.any():
            tangential.append(state.tangential_jacobian[mask])
            slip.append(state.slip[mask])
            k_t.append(state.tangential_stiffness[mask])
            history.append(state.committed_force[mask])
            friction.append(np.full(int(mask.sum()), state.friction))
            pair.append(position[start: start + count][mask])
            limit.append(state.friction * state.forces[mask])
        start += count
    n = normal.shape[0]
    if tangential:
        stacked = sp.vstack([normal] + tangential, format="csr")
        values = np.concatenate([gap[work]] + slip)
    else:
        stacked, values = normal, gap[work]
    rows = FrictionRows(n, _joined(pair).astype(int), _joined(friction), _joined(history))
    k = np.concatenate([np.concatenate([s.stiffness for s in states])[work], _joined(k_t)])
    limit = _joined(limit)
    matrix = stacked[:, free].tocsr()
    q = values + matrix @ (base - u[free])
    used = np.unique(matrix.indices)
    matrix_used = matrix[:, used]
    flexibility = condensation.flexibility(used)
    delassus = np.asarray((matrix_used @ (matrix_used @ flexibility).T).T)
    delassus = 0.5 * (delassus + delassus.T)
    modes = np.asarray((matrix @ condensation.modes).todense())
    piece = pieces(rows, k, values, limit)
    solved = coulomb_problem(delassus, k, q, modes, drive_modes, condensation.amplitudes(u),
                             rows, limit, piece, tolerance_n)
    if solved is None:
        return None
    return (matrix,) + solved
