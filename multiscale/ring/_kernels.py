r"""Compiled kernels of the ring model: energy and forces, the FIRE loop, sanity checks.

All degrees of freedom live in one array ``x`` of shape (n_nodes + n_disks, 2):
the wall nodes first, then the disk centres. The energy is

.. math::

    \Pi = \sum_s \tfrac12 k_s (\ell_s - \ell^0_s)^2
        + \sum_j \tfrac12 k_j (\theta_j - \theta_j^0)^2
        + \sum_{c} \tfrac{\epsilon_c}{\alpha_c} \xi_c^{\alpha_c}
        + \sum_{w} \tfrac12 k_{ww} (t - d_w)^2
        + P h A_{out} + T\,\mathrm{perimeter}(\mathrm{hull}) - \sum_i F_i\cdot x_i

(wall segments, angle springs: the flexure hinges and the walls' bending, disk-disk
and disk-wall contacts with per-pair energy scales, wall-wall contacts
(:mod:`multiscale.ring._wall_contact`), hydrostatic pressure, cord, dead shear
forces); displacement-driven grips remove the force along their direction. The
angle is :math:`\theta = \operatorname{atan2}(a \times b, a\cdot b)` of the two
segments :math:`a = x_p - x_i`, :math:`b = x_q - x_i`, well defined for any angle;
:math:`\theta - \theta^0` is wrapped to :math:`(-\pi, \pi]`.

The kernels are private: :mod:`multiscale.ring.model` binds the fixed arrays
(a :class:`RingSystem`); :func:`ring_fire` is the shared FIRE 2.0 loop
(:func:`multiscale.dem.fire.fire_loop`) on it.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from multiscale.dem.fire import _call_forces, fire_loop
from multiscale.dem.potentials import (
    add_wall_force,
    closest_point_on_segment,
    disk_wall,
    point_wall,
    repulsive_contact,
)
from multiscale.ring._friction import disk_disk_friction, disk_wall_friction, friction_forces
from multiscale.ring._wall_contact import merged_wall_overlaps, wall_contact_energy

# indices of the energy parts (the stored ones first, then the loads' potentials); the
# buffer has two more entries: the Verlet flag and the friction's dissipation
BOND, HINGE, BENDING, CONTACT, WALL, FRICTION, PRESSURE, CORD, SHEAR = range(9)
N_PARTS = 9
#: ``parts[REBUILD] == 1``: a wall node moved more than half the skin since the wall
#: contact list was built (the forces were zeroed, see :func:`ring_energy_forces`).
REBUILD = 9
#: ``parts[DISSIPATED]``: the work friction would dissipate if the step ended here.
DISSIPATED = 10
PARTS_BUFFER = 11


@njit(cache=True)
def _push_hull(points, hull, k, lowest, i):
    """Append point i to the chain ``hull[:k]``, first dropping the points that would
    not turn left (never below ``lowest`` entries); returns the new length."""
    while k >= lowest:
        a, b = hull[k - 2], hull[k - 1]
        cross = ((points[b, 0] - points[a, 0]) * (points[i, 1] - points[a, 1])
                 - (points[b, 1] - points[a, 1]) * (points[i, 0] - points[a, 0]))
        if cross > 0.0:
            break
        k -= 1
    hull[k] = i
    return k + 1


@njit(cache=True)
def convex_hull(points, order=None):
    """Indices of the convex hull of ``points`` (m, 2), counter-clockwise (monotone chain).

    ``order`` (m,) int, optional: a permutation of the points, sorted in place by
    ``x + 1e-12 y`` (an insertion sort, linear when it is nearly sorted already: the
    order of the last call, as a ring's outer nodes barely move between two force
    evaluations). Without it the points are sorted from scratch.
    """
    m = points.shape[0]
    key = points[:, 0] + 1e-12 * points[:, 1]
    if order is None or order.shape[0] != m:
        order = np.argsort(key)
    else:
        for t in range(1, m):
            i = order[t]
            k = key[i]
            u = t - 1
            while u >= 0 and key[order[u]] > k:
                order[u + 1] = order[u]
                u -= 1
            order[u + 1] = i
    hull = np.empty(2 * m, dtype=np.int64)
    k = 0
    for t in range(m):  # lower chain
        k = _push_hull(points, hull, k, 2, order[t])
    lower = k + 1
    for t in range(m - 2, -1, -1):  # upper chain
        k = _push_hull(points, hull, k, lower, order[t])
    return hull[: k - 1].copy()


@njit(cache=True)
def ring_energy_forces(x, f, n_nodes, bonds, rest, k_bond, joints, theta0, k_joint, n_hinges,
                       radii, half_t, pp, eps_pp, alpha_pp, pw, pw_live, eps_pw, alpha_pw,
                       ww, k_ww, wall_t, x_ref, max_move2,
                       outer, p_h, tension, load_nodes, load_forces, load_ref,
                       slide_nodes, slide_dirs, free, parts, rot0, mu_pp, mu_pw, kappa, x0,
                       ut_pp, ut_pw, sub_cap, sub_k, anchor, start_pp, start_pw, hull_order,
                       pw_group, n_groups):
    """Energy of the ring at ``x``; forces added to ``f`` (give zeros), parts into ``parts``.

    After ``x, f`` come the fields of a :class:`RingSystem`, in order: this is the
    ring's forces in :func:`multiscale.dem.fire.fire_loop`.

    Parameters
    ----------
    x : (n_nodes + n_disks, 2)
    bonds : (B, 2) int, rest, k_bond : (B,)
        Wall segments.
    joints : (J, 3) int rows ``(node, previous, next)``; theta0, k_joint : (J,)
        Angle springs: the first ``n_hinges`` are the hinges, the rest wall bending.
    radii : (n_disks,); half_t : half wall thickness
    pp : (P, 2) disk pairs, eps_pp : (P,), alpha_pp; pw : (Q, 2) (disk, bond), eps_pw, alpha_pw
    pw_live : (L,) int, increasing
        The pairs of ``pw`` evaluated (a Verlet list: those within the skin of contact
        when it was made; the others cannot touch before a row moves half the skin)
    ww : (W, 2) (node, segment) wall-contact candidates, k_ww, wall_t (the thickness)
    x_ref : (n_nodes + n_disks, 2) wall nodes and disk centres when ``ww`` and
        ``pw_live`` were listed; max_move2 : (skin / 2)^2
    outer : (M,) node indices of the outer wall, counter-clockwise
    p_h : pressure times height (N/mm); tension : cord tension (N)
    load_nodes : (K,) int, load_forces : (K, 2), load_ref : (K, 2) dead forces
    slide_nodes : (L,) int, slide_dirs : (L, 2) unit vectors along which those nodes
        cannot move (their force along it is removed: a displacement-driven grip)
    free : (rows,) float, 1 for a free row, 0 for a fixed one
    parts : (PARTS_BUFFER,)
    rot0, mu_pp, mu_pw, kappa, x0, ut_pp, ut_pw, sub_cap, sub_k, anchor, start_pp, start_pw
        Friction (:func:`multiscale.ring._friction.friction_forces`): the first row of
        the disks' arc coordinates (-1: none), the history at the step's start ``x0``,
        the substrate's drag, the contacts' stiffness and force at ``x0``
        (:func:`multiscale.ring._friction.contact_start`); off when both mu are 0 and
        ``sub_cap`` is empty. The contacts' springs are added in the normal contacts'
        loops, which have their geometry and normal force at hand.
    hull_order : (M,) int
        Scratch: the outer nodes sorted along x at the last evaluation, which the cord's
        convex hull sorts again from (:func:`convex_hull`; empty: sorted afresh).
    pw_group : (Q,) int, n_groups
        Each pair's ``(disk, wall)`` index: a disk's overlaps with the segments of one
        wall are one contact (:func:`multiscale.ring._wall_contact.merged_wall_overlaps`;
        empty: every pair its own contact).

    If a wall node or disk is farther than ``sqrt(max_move2)`` from ``x_ref`` the lists
    may miss a contact: the forces are left at zero, ``parts[REBUILD]`` is set and
    the energy is 0, so that FIRE stops at once (as if converged) and the driver
    (:func:`multiscale.ring.relax.relax`) lists the candidates again and goes on.
    """
    parts[:] = 0.0
    if max_move2 < np.inf:
        for i in range(x_ref.shape[0]):
            dx = x[i, 0] - x_ref[i, 0]
            dy = x[i, 1] - x_ref[i, 1]
            if dx * dx + dy * dy > max_move2:
                parts[REBUILD] = 1.0
                return 0.0
    # wall segments: axial springs
    for b in range(bonds.shape[0]):
        i, j = bonds[b, 0], bonds[b, 1]
        dx = x[j, 0] - x[i, 0]
        dy = x[j, 1] - x[i, 1]
        length = np.sqrt(dx * dx + dy * dy)
        stretch = length - rest[b]
        parts[BOND] += 0.5 * k_bond[b] * stretch * stretch
        if length > 0.0:
            g = k_bond[b] * stretch / length
            f[i, 0] += g * dx
            f[i, 1] += g * dy
            f[j, 0] -= g * dx
            f[j, 1] -= g * dy
    # angle springs: hinges, then wall bending
    for c in range(joints.shape[0]):
        k = k_joint[c]
        if k == 0.0:
            continue
        i, p, q = joints[c, 0], joints[c, 1], joints[c, 2]
        ax = x[p, 0] - x[i, 0]
        ay = x[p, 1] - x[i, 1]
        bx = x[q, 0] - x[i, 0]
        by = x[q, 1] - x[i, 1]
        cr = ax * by - ay * bx
        dt = ax * bx + ay * by
        theta = np.arctan2(cr, dt)
        d = theta - theta0[c]
        while d > np.pi:
            d -= 2.0 * np.pi
        while d <= -np.pi:
            d += 2.0 * np.pi
        parts[HINGE if c < n_hinges else BENDING] += 0.5 * k * d * d
        n2 = cr * cr + dt * dt
        if n2 <= 0.0:
            continue
        m = -k * d / n2  # force = -k d dtheta/dx
        gax = dt * by - cr * bx
        gay = -dt * bx - cr * by
        gbx = -dt * ay - cr * ax
        gby = dt * ax - cr * ay
        f[p, 0] += m * gax
        f[p, 1] += m * gay
        f[q, 0] += m * gbx
        f[q, 1] += m * gby
        f[i, 0] -= m * (gax + gbx)
        f[i, 1] -= m * (gay + gby)
    # disk-disk contacts
    for c in range(pp.shape[0]):
        j, k = n_nodes + pp[c, 0], n_nodes + pp[c, 1]
        dx = x[j, 0] - x[k, 0]
        dy = x[j, 1] - x[k, 1]
        sigma = radii[pp[c, 0]] + radii[pp[c, 1]]
        r2 = dx * dx + dy * dy
        if r2 >= sigma * sigma:
            continue
        r = np.sqrt(r2)
        xi = 1.0 - r / sigma
        e, g = repulsive_contact(xi, eps_pp[c], sigma, alpha_pp)
        parts[CONTACT] += e
        if mu_pp > 0.0:
            e, lost = disk_disk_friction(x, f, c, j, k, pp[c, 0], pp[c, 1], dx, dy, r, sigma,
                                         g, rot0, mu_pp, x0, ut_pp, start_pp, False, ut_pp)
            parts[FRICTION] += e
            parts[DISSIPATED] += lost
        if r > 0.0:
            g /= r
            f[j, 0] += g * dx
            f[j, 1] += g * dy
            f[k, 0] -= g * dx
            f[k, 1] -= g * dy
    # disk-wall contacts (and their tangential springs)
    # one contact per disk and wall: its segments' overlaps merged
    xi_w, share_w, carrier_w = merged_wall_overlaps(x, n_nodes, radii, half_t, bonds, pw,
                                                    pw_live, pw_group, n_groups)
    for t in range(pw_live.shape[0]):
        if xi_w[t] == 0.0:
            continue
        c = pw_live[t]
        d_ = pw[c, 0]
        j = n_nodes + d_
        # the walls' nodes and the disks are rows of the same array x
        a, b, s, dx, dy, dist, gap = disk_wall(x, j, x, bonds, pw[c, 1], half_t)
        e, g = repulsive_contact(xi_w[t], eps_pw[c], radii[d_], alpha_pw)
        if carrier_w[t]:
            parts[CONTACT] += e
        g *= share_w[t]
        if mu_pw > 0.0:
            e, lost = disk_wall_friction(x, f, c, j, d_, a, b, s, dx, dy, dist, gap, g, rot0,
                                         radii, half_t, mu_pw, x0, ut_pw, start_pw, False,
                                         ut_pw)
            parts[FRICTION] += e
            parts[DISSIPATED] += lost
        if dist > 0.0:
            g /= dist
            add_wall_force(f, j, f, a, b, s, g * dx, g * dy)
    # wall-wall contacts
    if ww.shape[0] > 0:
        parts[WALL] = wall_contact_energy(x, ww, bonds, wall_t, k_ww, f)
    # friction: tangential springs of the contacts, the substrate's drag
    if mu_pp > 0.0 or mu_pw > 0.0 or sub_cap.shape[0] > 0:
        e, lost = friction_forces(
            x, f, n_nodes, rot0, radii, half_t, bonds, pp, eps_pp, alpha_pp, pw, pw_live,
            eps_pw, alpha_pw, mu_pp, mu_pw, kappa, x0, ut_pp, ut_pw, sub_cap, sub_k, anchor,
            start_pp, start_pw, False, False, ut_pp, ut_pw, anchor, pw_group, n_groups)
        parts[FRICTION] += e
        parts[DISSIPATED] += lost
    # hydrostatic pressure: P h A_out
    m_out = outer.shape[0]
    if p_h != 0.0:
        area = 0.0
        for t in range(m_out):
            i, j = outer[t], outer[(t + 1) % m_out]
            area += x[i, 0] * x[j, 1] - x[j, 0] * x[i, 1]
        parts[PRESSURE] = 0.5 * p_h * area
        for t in range(m_out):
            i, nxt, prv = outer[t], outer[(t + 1) % m_out], outer[t - 1]
            f[i, 0] -= 0.5 * p_h * (x[nxt, 1] - x[prv, 1])
            f[i, 1] -= 0.5 * p_h * (x[prv, 0] - x[nxt, 0])
    # cord: T * perimeter of the convex hull of the outer nodes
    if tension != 0.0:
        pts = np.empty((m_out, 2))
        for t in range(m_out):
            pts[t, 0] = x[outer[t], 0]
            pts[t, 1] = x[outer[t], 1]
        hull = convex_hull(pts, hull_order)
        h = hull.shape[0]
        for t in range(h):
            i, j = outer[hull[t]], outer[hull[(t + 1) % h]]
            dx = x[j, 0] - x[i, 0]
            dy = x[j, 1] - x[i, 1]
            length = np.sqrt(dx * dx + dy * dy)
            parts[CORD] += tension * length
            if length > 0.0:
                g = tension / length
                f[i, 0] += g * dx
                f[i, 1] += g * dy
                f[j, 0] -= g * dx
                f[j, 1] -= g * dy
    # dead forces
    for t in range(load_nodes.shape[0]):
        i = load_nodes[t]
        f[i, 0] += load_forces[t, 0]
        f[i, 1] += load_forces[t, 1]
        parts[SHEAR] -= (load_forces[t, 0] * (x[i, 0] - load_ref[t, 0])
                         + load_forces[t, 1] * (x[i, 1] - load_ref[t, 1]))
    # constraints: sliding grips, then fixed rows
    for t in range(slide_nodes.shape[0]):
        i = slide_nodes[t]
        along = f[i, 0] * slide_dirs[t, 0] + f[i, 1] * slide_dirs[t, 1]
        f[i, 0] -= along * slide_dirs[t, 0]
        f[i, 1] -= along * slide_dirs[t, 1]
    for i in range(f.shape[0]):
        f[i, 0] *= free[i]
        f[i, 1] *= free[i]
    total = 0.0
    for t in range(N_PARTS):
        total += parts[t]
    return total


# empty friction arrays (never written: the friction kernel only writes in its update)
_NONE = np.zeros(0)
_NONE2 = np.zeros((0, 2))
_NO_ORDER = np.zeros(0, dtype=np.int64)


class RingSystem(NamedTuple):
    """The arguments of :func:`ring_energy_forces` after ``x, f``, in its order: the
    fixed arrays, the buffer ``parts`` (PARTS_BUFFER,) that receives the energy's
    parts (and the Verlet flag), then the friction's arrays (default: none)."""

    n_nodes: int
    bonds: np.ndarray
    rest: np.ndarray
    k_bond: np.ndarray
    joints: np.ndarray
    theta0: np.ndarray
    k_joint: np.ndarray
    n_hinges: int
    radii: np.ndarray
    half_t: float
    pp: np.ndarray
    eps_pp: np.ndarray
    alpha_pp: float
    pw: np.ndarray
    pw_live: np.ndarray
    eps_pw: np.ndarray
    alpha_pw: float
    ww: np.ndarray
    k_ww: float
    wall_t: float
    x_ref: np.ndarray
    max_move2: float
    outer: np.ndarray
    p_h: float
    tension: float
    load_nodes: np.ndarray
    load_forces: np.ndarray
    load_ref: np.ndarray
    slide_nodes: np.ndarray
    slide_dirs: np.ndarray
    free: np.ndarray
    parts: np.ndarray
    # friction (defaults: none)
    rot0: int = -1
    mu_pp: float = 0.0
    mu_pw: float = 0.0
    kappa: float = 0.0
    x0: np.ndarray = _NONE2
    ut_pp: np.ndarray = _NONE
    ut_pw: np.ndarray = _NONE
    sub_cap: np.ndarray = _NONE2
    sub_k: np.ndarray = _NONE2
    anchor: np.ndarray = _NONE2
    start_pp: np.ndarray = _NONE2
    start_pw: np.ndarray = _NONE2
    # the cord's hull: the outer nodes' order along x at the last evaluation (a cache)
    hull_order: np.ndarray = _NO_ORDER
    # a disk's contacts with the segments of one wall merged (empty: none merged)
    pw_group: np.ndarray = _NO_ORDER
    n_groups: int = 0


@njit(cache=True)
def ring_fire(system, x, v, f, scalars, params, force_tolerance, max_steps):
    """FIRE 2.0 on all degrees of freedom of the ring, in place; a FireRun.

    The shared loop (:func:`multiscale.dem.fire.fire_loop`): ``v`` and
    ``scalars`` carry the state between calls, so a driver can run in chunks.
    A run that ends with ``system.parts[REBUILD] == 1`` stopped because the wall
    contact list must be rebuilt, not because it converged.
    """
    return fire_loop(ring_energy_forces, system, x, v, f, scalars, params, force_tolerance,
                     max_steps)


@njit(cache=True)
def ring_hessian(system, x, keep, step):
    """The Hessian of the ring's potential over the flat coordinates ``keep``
    (``2 * row + axis``) by central differences of its forces with ``step`` (mm), not yet
    symmetrised, and whether a contact list went stale (then the matrix is void).

    Column ``j``: ``(f(x - step e_j) - f(x + step e_j)) / (2 step)`` at the rows of
    ``keep``; the forces of one compiled evaluation per side.
    """
    n = keep.shape[0]
    h = np.empty((n, n))
    xp = x.copy()
    fp = np.zeros_like(x)
    fm = np.zeros_like(x)
    stale = False
    for col in range(n):
        r, a = keep[col] // 2, keep[col] % 2
        xp[r, a] = x[r, a] + step
        fp[:] = 0.0
        _call_forces(ring_energy_forces, xp, fp, system)
        stale = stale or system.parts[REBUILD] != 0.0
        xp[r, a] = x[r, a] - step
        fm[:] = 0.0
        _call_forces(ring_energy_forces, xp, fm, system)
        stale = stale or system.parts[REBUILD] != 0.0
        xp[r, a] = x[r, a]
        for row in range(n):
            q, b = keep[row] // 2, keep[row] % 2
            h[row, col] = (fm[q, b] - fp[q, b]) / (2.0 * step)
    return h, stale


# ----------------------------------------------------------------- sanity checks
@njit(cache=True)
def _segment_distance(p0x, p0y, p1x, p1y, q0x, q0y, q1x, q1y):
    """Distance between segments p0-p1 and q0-q1 (0 if they cross)."""
    def orient(ax, ay, bx, by, cx, cy):
        return (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)

    o1 = orient(p0x, p0y, p1x, p1y, q0x, q0y)
    o2 = orient(p0x, p0y, p1x, p1y, q1x, q1y)
    o3 = orient(q0x, q0y, q1x, q1y, p0x, p0y)
    o4 = orient(q0x, q0y, q1x, q1y, p1x, p1y)
    if ((o1 > 0) != (o2 > 0)) and ((o3 > 0) != (o4 > 0)) and o1 != 0 and o2 != 0 \
            and o3 != 0 and o4 != 0:
        return 0.0
    best = 1e300
    for px, py, ax, ay, bx, by in ((p0x, p0y, q0x, q0y, q1x, q1y),
                                   (p1x, p1y, q0x, q0y, q1x, q1y),
                                   (q0x, q0y, p0x, p0y, p1x, p1y),
                                   (q1x, q1y, p0x, p0y, p1x, p1y)):
        s, cx, cy = closest_point_on_segment(px, py, ax, ay, bx, by)
        d = np.sqrt((px - cx) ** 2 + (py - cy) ** 2)
        if d < best:
            best = d
    return best


@njit(cache=True)
def closest_walls(x, bonds, min_distance):
    """The first pair of bonds without a common node closer than ``min_distance``.

    Sweep and prune on the bonds' x-extents (cost ~ linear in the number of
    bonds). Returns ``(b1, b2, distance)`` or ``(-1, -1, inf)``.
    """
    nb = bonds.shape[0]
    lo = np.empty(nb)
    hi = np.empty(nb)
    for b in range(nb):
        xa, xb = x[bonds[b, 0], 0], x[bonds[b, 1], 0]
        lo[b] = min(xa, xb) - min_distance
        hi[b] = max(xa, xb) + min_distance
    order = np.argsort(lo)
    for t in range(nb):
        b1 = order[t]
        for u in range(t + 1, nb):
            b2 = order[u]
            if lo[b2] > hi[b1]:
                break
            i1, j1 = bonds[b1, 0], bonds[b1, 1]
            i2, j2 = bonds[b2, 0], bonds[b2, 1]
            if i1 == i2 or i1 == j2 or j1 == i2 or j1 == j2:
                continue
            ylo1 = min(x[i1, 1], x[j1, 1])
            yhi1 = max(x[i1, 1], x[j1, 1])
            ylo2 = min(x[i2, 1], x[j2, 1])
            yhi2 = max(x[i2, 1], x[j2, 1])
            if ylo2 > yhi1 + min_distance or ylo1 > yhi2 + min_distance:
                continue
            d = _segment_distance(x[i1, 0], x[i1, 1], x[j1, 0], x[j1, 1],
                                  x[i2, 0], x[i2, 1], x[j2, 0], x[j2, 1])
            if d < min_distance:
                return b1, b2, d
    return -1, -1, np.inf


@njit(cache=True)
def escaped_disks(x, n_nodes, cell_loops, disk_cells, radii, half_t, max_overlap):
    """The first disk whose centre left its cell or that overlaps a wall too deeply.

    ``cell_loops`` (n_cells, V) node loops (counter-clockwise). A disk fails if its
    centre is not inside its cell's centre-line polygon (winding number) or its
    overlap with a wall face exceeds ``max_overlap`` times its radius. Returns
    ``(disk, overlap_over_radius)`` or ``(-1, 0)``.
    """
    nv = cell_loops.shape[1]
    for d in range(radii.shape[0]):
        k = disk_cells[d]
        px, py = x[n_nodes + d, 0], x[n_nodes + d, 1]
        winding = 0
        worst = -1e300
        for e in range(nv):
            a, b = cell_loops[k, e], cell_loops[k, (e + 1) % nv]
            ax, ay, bx, by = x[a, 0], x[a, 1], x[b, 0], x[b, 1]
            cross = (bx - ax) * (py - ay) - (by - ay) * (px - ax)
            if ay <= py:
                if by > py and cross > 0.0:
                    winding += 1
            elif by <= py and cross < 0.0:
                winding -= 1
            gap = point_wall(px, py, ax, ay, bx, by, half_t)[4]
            overlap = (radii[d] - gap) / radii[d]
            if overlap > worst:
                worst = overlap
        if winding == 0 or worst > max_overlap:
            return d, worst
    return -1, 0.0


@njit(cache=True)
def bad_cells(x, cell_loops):
    """The first cell whose polygon is not simple or has area <= 0; -1 if none."""
    n, nv = cell_loops.shape
    for k in range(n):
        area = 0.0
        for e in range(nv):
            a, b = cell_loops[k, e], cell_loops[k, (e + 1) % nv]
            area += x[a, 0] * x[b, 1] - x[b, 0] * x[a, 1]
        if area <= 0.0:
            return k
        for e1 in range(nv):
            for e2 in range(e1 + 2, nv):
                if e1 == 0 and e2 == nv - 1:
                    continue
                a1, b1 = cell_loops[k, e1], cell_loops[k, (e1 + 1) % nv]
                a2, b2 = cell_loops[k, e2], cell_loops[k, (e2 + 1) % nv]
                d = _segment_distance(x[a1, 0], x[a1, 1], x[b1, 0], x[b1, 1],
                                      x[a2, 0], x[a2, 1], x[b2, 0], x[b2, 1])
                if d == 0.0:
                    return k
    return -1
