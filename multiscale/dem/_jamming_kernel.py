"""Compiled parts of the jamming protocol: one whole trial runs in numba.

Reduced units: ``eps_pp = eps_pb = 1``, lengths in the cell's units (mm); the
pressure is reported in ``eps / sigma^2`` with ``sigma`` the mean disk diameter.
Radii are ``scale * ratios``. The parameters travel in one typed record,
:class:`JammingKernelParams` (built by
:meth:`multiscale.dem.jamming.JammingParams.kernel_params`); the disks and walls
in a :class:`multiscale.dem.contacts.DiskSystem` whose radii array the protocol
rescales in place; every minimisation is the shared FIRE loop
(:func:`multiscale.dem.relax.relax_kernel`).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from multiscale.dem.contacts import DiskSystem, overlap_mask
from multiscale.dem.fire import CONVERGED, FireKernelParams, fire_start, max_force
from multiscale.dem.newton import newton_polish
from multiscale.dem.potentials import disk_wall
from multiscale.dem.relax import relax_kernel
from multiscale.dem.stress import virial_pressure

# status codes of a trial
JAMMED = 0
NO_CONVERGENCE = 1
PRESSURE_JUMP = 2
MAX_GROWTH = 3
STATUS_NAMES = ("jammed", "no_convergence", "pressure_jump", "max_growth_steps")

# outcomes of an exact separation
FAILED, UNTOUCHED, MOVED = 0, 1, 2

# largest displacement of a disk in one exact separation, in units of its radius
MAX_SEPARATION = 0.1


class JammingKernelParams(NamedTuple):
    """The protocol's parameters as the compiled kernels read them (see
    :class:`multiscale.dem.jamming.JammingParams` for their meaning)."""

    target_pressure: float
    pressure_tolerance: float
    growth_step: float
    min_step: float
    force_tolerance: float
    newton_start_tolerance: float
    use_newton: bool
    alpha: float
    max_relax_steps: int
    max_growth_steps: int
    max_fire_steps: int
    fire: FireKernelParams


@njit(cache=True)
def contact_scale(pos, ratios, nodes, segments, half_thickness, pp, pw):
    """The radius scale at which the first contact forms (positions fixed)."""
    best = np.inf
    for c in range(pp.shape[0]):
        j, k = pp[c, 0], pp[c, 1]
        r = np.sqrt((pos[j, 0] - pos[k, 0]) ** 2 + (pos[j, 1] - pos[k, 1]) ** 2)
        best = min(best, r / (ratios[j] + ratios[k]))
    for c in range(pw.shape[0]):
        j = pw[c, 0]
        gap = disk_wall(pos, j, nodes, segments, pw[c, 1], half_thickness)[6]
        best = min(best, gap / ratios[j])
    return best


@njit(cache=True)
def fire_relax(pos, system, params, force_tolerance, max_steps, forces):
    """FIRE 2.0 relaxation in place (eps = 1) to ``force_tolerance`` (eps / sigma).

    Returns ``(converged, n_steps)``. The initial step is ``params.fire.dt`` in
    units of the stiffest contact's ``1 / omega`` at the current radii.
    """
    radii = system.radii
    r_min = radii.min()
    k = max(1.0 / (2.0 * r_min) ** 2, 1.0 / r_min**2) * (system.alpha - 1.0)
    dt = params.fire.dt / np.sqrt(k)
    # the force tolerance is in eps / sigma: scale it by the mean diameter
    ftol = force_tolerance / (2.0 * radii.mean())
    run = relax_kernel(system, pos, np.zeros_like(pos), forces, fire_start(params.fire, dt),
                       params.fire, ftol, max_steps)
    return run.status == CONVERGED, run.n_steps


@njit(cache=True)
def _cholesky_solve(g, rhs, m, chol, y):
    """Solve ``g[:m, :m] y = rhs[:m]`` by Cholesky; False if g is not safely positive."""
    scale = 0.0
    for i in range(m):
        scale = max(scale, g[i, i])
    for i in range(m):
        for j in range(i + 1):
            acc = g[i, j]
            for k in range(j):
                acc -= chol[i, k] * chol[j, k]
            if i == j:
                if acc <= 1e-10 * scale:
                    return False
                chol[i, i] = np.sqrt(acc)
            else:
                chol[i, j] = acc / chol[j, j]
    for i in range(m):
        acc = rhs[i]
        for k in range(i):
            acc -= chol[i, k] * y[k]
        y[i] = acc / chol[i, i]
    for i in range(m - 1, -1, -1):
        acc = y[i]
        for k in range(i + 1, m):
            acc -= chol[k, i] * y[k]
        y[i] = acc / chol[i, i]
    return True


@njit(cache=True)
def separate(pos, radii, nodes, segments, half_thickness, pp, pw, max_iter):
    """Remove all overlaps with the smallest displacement, if the packing is unjammed.

    Solves ``min |dx|^2`` subject to ``n_c . (dx_j - dx_k) >= delta_c`` for every
    contact c (an active-set method on the contacts linearised at the current
    positions; the distance is convex in the displacement, so a satisfied
    linear constraint leaves the contact open). This is where an overdamped
    relaxation from a slightly overlapping, unjammed state ends: the
    zero-energy state nearest to it. Returns False (``pos`` unchanged) when the
    overlaps cannot all be removed -- the packing is jammed (more contacts than
    degrees of freedom, or dependent contacts), or the active set does not
    settle in ``max_iter`` linearisations.
    """
    n = pos.shape[0]
    n_pp, n_pw = pp.shape[0], pw.shape[0]
    n_c = n_pp + n_pw
    ws = _workspace(n, n_c)
    return FAILED != _separate(pos, radii, nodes, segments, half_thickness, pp, pw, max_iter, ws[0],
                     ws[1], ws[2], ws[3], ws[4], ws[5], ws[6], ws[7], ws[8], ws[9], ws[10])


@njit(cache=True)
def _workspace(n, n_c):
    return (np.zeros((n_c, 2)), np.zeros(n_c), np.empty(n_c, dtype=np.int64),
            np.empty(n_c, dtype=np.int64), np.zeros(n_c, dtype=np.bool_),
            np.empty(n_c, dtype=np.int64), np.zeros((2 * n, 2 * n)), np.zeros((2 * n, 2 * n)),
            np.zeros(2 * n), np.zeros(2 * n), np.empty((n, 2)))


@njit(cache=True)
def _separate(pos, radii, nodes, segments, half_thickness, pp, pw, max_iter, normal, gap,
              first, second, active, idx, g, chol, rhs, y, x):
    n = pos.shape[0]
    n_pp, n_pw = pp.shape[0], pw.shape[0]
    n_c = n_pp + n_pw
    for c in range(n_pp):
        first[c] = pp[c, 0]
        second[c] = pp[c, 1]
    for c in range(n_pw):
        first[n_pp + c] = pw[c, 0]
        second[n_pp + c] = -1
    active[:] = False
    x[:] = pos
    moved = False
    for _ in range(max_iter):
        any_overlap = False
        for c in range(n_pp):
            j, k = first[c], second[c]
            dx = x[j, 0] - x[k, 0]
            dy = x[j, 1] - x[k, 1]
            r2 = dx * dx + dy * dy
            sigma = radii[j] + radii[k]
            if not active[c] and r2 >= sigma * sigma:
                gap[c] = 1.0  # apart and not constrained: only the sign matters
                continue
            r = np.sqrt(r2)
            if r == 0.0:
                return FAILED
            normal[c, 0] = dx / r
            normal[c, 1] = dy / r
            gap[c] = r - sigma
        for c in range(n_pw):
            j = pw[c, 0]
            a, b, s, dx, dy, dist, wall_gap = disk_wall(x, j, nodes, segments, pw[c, 1],
                                                        half_thickness)
            if dist == 0.0:
                return FAILED
            normal[n_pp + c, 0] = dx / dist
            normal[n_pp + c, 1] = dy / dist
            gap[n_pp + c] = wall_gap - radii[j]
        for c in range(n_c):
            if gap[c] < 0.0:
                active[c] = True
                any_overlap = True
        if not any_overlap:
            pos[:] = x
            return MOVED if moved else UNTOUCHED
        settled = False
        m = 0
        for _ in range(n_c + 1):
            m = 0
            for c in range(n_c):
                if active[c]:
                    idx[m] = c
                    m += 1
            if m > 2 * n:
                return FAILED  # more contacts than degrees of freedom: jammed
            # Gram matrix of the constraint rows: rows share a disk or not
            for p in range(m):
                cp = idx[p]
                for q in range(p + 1):
                    cq = idx[q]
                    dot = normal[cp, 0] * normal[cq, 0] + normal[cp, 1] * normal[cq, 1]
                    val = 0.0
                    jp, kp, jq, kq = first[cp], second[cp], first[cq], second[cq]
                    if jp == jq:
                        val += dot
                    if jp == kq:
                        val -= dot
                    if kp >= 0 and kp == jq:
                        val -= dot
                    if kp >= 0 and kp == kq:
                        val += dot
                    g[p, q] = val
                    g[q, p] = val
                rhs[p] = -gap[cp]
            if not _cholesky_solve(g, rhs, m, chol, y):
                return FAILED  # dependent contacts: a rigid cluster
            worst = -1
            for p in range(m):
                if y[p] < 0.0 and (worst < 0 or y[p] < y[worst]):
                    worst = p
            if worst < 0:
                settled = True
                break
            active[idx[worst]] = False  # this contact would pull: let it open
        if not settled:
            return FAILED
        # a hair beyond contact, so that round-off cannot leave an overlap
        step = rhs  # reuse: the displacement of each disk, flattened
        step[:] = 0.0
        for p in range(m):
            c = idx[p]
            amount = y[p] * (1.0 + 1e-9)
            j, k = first[c], second[c]
            step[2 * j] += amount * normal[c, 0]
            step[2 * j + 1] += amount * normal[c, 1]
            if k >= 0:
                step[2 * k] -= amount * normal[c, 0]
                step[2 * k + 1] -= amount * normal[c, 1]
        # the linearisation holds for displacements small against the disks; a large
        # one means a nearly rigid cluster: leave it to the minimiser
        for i in range(n):
            if step[2 * i] ** 2 + step[2 * i + 1] ** 2 > (MAX_SEPARATION * radii[i]) ** 2:
                return FAILED
        for i in range(n):
            x[i, 0] += step[2 * i]
            x[i, 1] += step[2 * i + 1]
        moved = True
    return FAILED


@njit(cache=True)
def relax(pos, system, params, forces, work, ws):
    """Minimise the energy of ``system`` (a DiskSystem, eps = 1) at fixed radii, in place.

    The fast path first tries the exact separation of an unjammed packing
    (:func:`separate`), then FIRE to a loose tolerance and Newton's method on the
    settled contact network; the plain path is FIRE alone. ``work`` (4,) int
    accumulates FIRE steps, Newton iterations, Newton successes and separations;
    ``ws`` is a :func:`_workspace`.

    Returns 0 if the relaxation failed, 1 if the largest force is below the
    tolerance, 2 if all overlaps were removed exactly (zero energy and pressure;
    the separated contacts left just touching), 3 if nothing overlapped.
    """
    s = system
    max_steps = params.max_relax_steps
    if params.use_newton:
        sep = _separate(pos, s.radii, s.nodes, s.segments, s.half_thickness, s.pp, s.pw, 20,
                        ws[0], ws[1], ws[2], ws[3], ws[4], ws[5], ws[6], ws[7], ws[8], ws[9],
                        ws[10])
        if sep != FAILED:
            work[3] += 1
            forces[:] = 0.0
            return 2 if sep == MOVED else 3
        # FIRE to a loose tolerance, then Newton to the tight one
        ftol_loose = params.newton_start_tolerance / (2.0 * s.radii.mean())
        ok, n = fire_relax(pos, s, params, params.newton_start_tolerance, max_steps, forces)
        work[0] += n
        if not ok:
            return 0
        ftol = params.force_tolerance / (2.0 * s.radii.mean())
        if max_force(forces) < ftol:
            return 1
        trial = pos.copy()
        ok, iters = newton_polish(trial, s.radii, s.nodes, s.segments, s.half_thickness, s.pp,
                                  s.pw, s.alpha, ftol, ftol_loose, forces)
        work[1] += iters
        if ok:
            pos[:] = trial
            work[2] += 1
            return 1
        # Newton could not finish (network changed or an unstable direction): FIRE it
        ok, n = fire_relax(pos, s, params, params.force_tolerance, max_steps, forces)
        work[0] += n
        return 1 if ok else 0
    ok, n = fire_relax(pos, s, params, params.force_tolerance, max_steps, forces)
    work[0] += n
    return 1 if ok else 0


@njit(cache=True)
def jam_trial(pos, ratios, nodes, segments, half_thickness, pp, pw, area, params, scale0,
              work):
    """Run the growth-and-bisection protocol from ``pos`` at radius scale ``scale0``.

    ``params`` is a :class:`JammingKernelParams`. ``pos`` is overwritten with the
    final configuration. Returns ``(status, scale, pressure, growth_steps)``;
    ``work`` (4,) int accumulates the work of :func:`relax`.
    """
    n = pos.shape[0]
    sigma_unit = 2.0 * ratios.mean()  # mean diameter per unit scale
    p_target = params.target_pressure
    state = pos.copy()
    state_scale = scale0
    step = params.growth_step
    trial = np.empty_like(pos)
    forces = np.zeros_like(pos)
    radii = np.empty(n)  # rescaled in place: the system sees the trial's radii
    system = DiskSystem(radii, nodes, segments, half_thickness, pp, pw, 1.0, 1.0, params.alpha,
                        np.zeros_like(nodes))
    state_touches = False  # whether the accepted state has any overlap
    just_separated = False  # whether it came from a separation
    growth = 0
    fast = params.use_newton
    ws = _workspace(n, pp.shape[0] + pw.shape[0])
    n_points = 0
    phi1 = p1 = phi2 = p2 = 0.0
    while True:
        if growth >= params.max_growth_steps or work[0] >= params.max_fire_steps:
            pos[:] = state
            return MAX_GROWTH, state_scale, 0.0, growth
        if not state_touches and not (just_separated and step > 1e-9):
            # (after a separation some contacts are left touching, within 1e-10 of a
            # radius: no jump is possible unless the step is below 1e-9)
            # nothing overlaps: the plain protocol's next growth steps are no-ops until
            # the first contact; jump over them on the same grid of phi
            s_contact = contact_scale(state, ratios, nodes, segments, half_thickness, pp, pw)
            ratio = s_contact / state_scale
            if ratio > 1.0:
                k = np.floor(2.0 * np.log(ratio) / np.log1p(step))
                if k >= 1.0:
                    candidate = state_scale * (1.0 + step) ** (0.5 * k)
                    if candidate < s_contact:
                        state_scale = candidate
                        growth += 1  # the skipped no-op steps are not work
        # the plain protocol tries the current step; the fast path, once two
        # relaxed states with P > 0 are known, tries the secant's prediction of
        # P = P_t inside the same bracket (near jamming P is nearly linear in phi)
        trial_step = step
        if fast and n_points == 2 and p2 != p1:
            slope = (p2 - p1) / (phi2 - phi1)
            if slope > 0.0:
                phi_pred = phi2 + (p_target - p2) / slope
                s_pred = phi_pred / (state_scale * state_scale) - 1.0
                if 0.0 < s_pred < step:
                    trial_step = s_pred
        trial_scale = state_scale * np.sqrt(1.0 + trial_step)
        for i in range(n):
            radii[i] = trial_scale * ratios[i]
        trial[:] = state
        growth += 1
        code = relax(trial, system, params, forces, work, ws)
        if code == 0:
            pos[:] = trial
            return NO_CONVERGENCE, trial_scale, 0.0, growth
        sigma = sigma_unit * trial_scale
        pressure = 0.0
        if code == 1:
            pressure = virial_pressure(trial, system, area) * sigma * sigma
        if abs(pressure - p_target) < params.pressure_tolerance * p_target:
            pos[:] = trial
            return JAMMED, trial_scale, pressure, growth
        if pressure > 0.0:
            # phi is proportional to scale^2: the secant works in scale^2
            phi1, p1 = phi2, p2
            phi2, p2 = trial_scale * trial_scale, pressure
            n_points = min(n_points + 1, 2)
        elif trial_step < step:
            n_points = 0  # the prediction fell below jamming: back to bisection
        if pressure < p_target:
            state[:] = trial
            state_scale = trial_scale
            just_separated = code == 2
            state_touches = code == 1 and (
                pressure > 0.0 or overlap_mask(trial, radii, nodes, segments, half_thickness,
                                               pp, pw).any())
            if trial_step < step:
                step -= trial_step  # stay inside the bracket below the last rejection
        elif trial_step < step:
            step = trial_step  # the prediction overshot: it bounds the bracket
        else:
            step *= 0.5
            if step < params.min_step:
                pos[:] = state
                return PRESSURE_JUMP, state_scale, pressure, growth
