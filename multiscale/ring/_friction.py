r"""Compiled kernel of the ring's friction: Coulomb contacts with tangential history, and
the substrate's drag.

Every disk-disk and disk-wall contact carries a tangential spring (Cundall & Strack,
Géotechnique 29, 47, 1979; the ``tangential linear_history`` of LAMMPS's granular pair
styles): its elongation :math:`u` is the relative tangential displacement of the two
surfaces at the contact point since the contact formed, the force on the first body
along the tangent :math:`\hat t = \hat z \times \hat n` is

.. math::

    F_t = -\operatorname{clip}(k_t u,\ -\mu F_n,\ \mu F_n),
    \qquad k_t = \kappa\, \frac{\partial F_n}{\partial \delta},

and the disks turn: the force acts at the contact point, at the radius :math:`R` from
each centre. Disk rotations are *arc coordinates* :math:`s = R\varphi` (mm), rows of the
state after the disk centres (two disks per row), so their generalised force is the
torque over the radius (N), like every other force of the minimiser.

Within one load step the elongation is the history :math:`u_0` at the start of the step
plus the relative tangential displacement since then, in the current contact frame (the
return mapping of an elasto-plastic law over the step). The spring's stiffness is taken
at the step's start and its limit is :math:`\mu \min(F_n, F_n^0)`: within a step the
law is then the gradient of the elasto-plastic potential of :math:`u` (up to the turn
of the contact frame) whenever the contact is not unloading, so the minimiser sees a
potential; with the current :math:`k_t(F_n)` and :math:`\mu F_n` the forces have a curl
and FIRE circles for 10^5 steps. A contact that forms during a step starts to rub in the
next one (its history starts at 0), one that opens drops its force at once.

- disk i against disk j (normal :math:`\hat n` from j to i, centres :math:`r` apart,
  :math:`\sigma = R_i + R_j`): :math:`\Delta u = (\Delta x_i - \Delta x_j)\cdot\hat t
  - \tfrac{r}{\sigma}(\Delta s_i + \Delta s_j)`: the contact point at the lever arms
  :math:`R_i r/\sigma` and :math:`R_j r/\sigma`, which add up to :math:`r`;
- disk against a wall segment a-b (normal from the wall to the disk, contact at the
  wall's face, ``t/2`` from its centre-line and ``gap`` from the disk's centre, closest
  point at parameter ``s``): :math:`\Delta u = (\Delta x_d - (1-s)\Delta x_a - s\Delta
  x_b)\cdot\hat t - \tfrac{gap}{R}\Delta s_d - \tfrac t2 \Delta\theta_{ab}`, with
  :math:`\Delta\theta_{ab}` the segment's rotation.

Both vanish exactly for a rigid rotation of the pair (the law is objective), and the
forces, applied at those arms, conserve linear and angular momentum exactly.

At the end of a converged step the history becomes the elastic part
(:math:`u` where it sticks, :math:`\pm\mu F_n/k_t` where it slides, 0 where the contact
opened) and the step dissipates :math:`\mu F_n (|u| - \mu F_n/k_t)` per sliding contact.

The substrate drags every wall node and disk the same way: a stick spring of stiffness
``cap / stick`` on the displacement since the point last slid, capped at the Coulomb
force ``cap`` = mu_s x the weight resting on it (isotropic in the plane), and a disk's
turning by the torque :math:`\tfrac23 \mu_s W R` of a uniformly loaded face.

The elastic energy of all the springs is returned (the stored part of the friction);
the forces are the law's, not minus a gradient (friction is not conservative).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from multiscale.dem.potentials import (
    add_wall_force,
    disk_wall,
    repulsive_contact,
    repulsive_stiffness,
)
from multiscale.ring._wall_contact import merged_wall_overlaps


@njit(cache=True, inline="always")
def _arc(x, rot0, d):
    """Arc coordinate R phi of disk d (0 when the model has no rotations)."""
    if rot0 < 0:
        return 0.0
    return x[rot0 + d // 2, d % 2]


@njit(cache=True, inline="always")
def _add_arc(f, rot0, d, value):
    if rot0 >= 0:
        f[rot0 + d // 2, d % 2] += value


@njit(cache=True, inline="always")
def _coulomb(u, kt, cap):
    """``(force, elastic u, dissipated)`` of a tangential spring of elongation ``u``.

    The force is the spring's ``kt u`` clipped to ``cap``; where it slides the elastic
    elongation is ``cap / kt`` and the work dissipated ``cap (|u| - cap / kt)``.
    """
    trial = kt * u
    if abs(trial) <= cap:
        return trial, u, 0.0
    sign = 1.0 if u > 0.0 else -1.0
    elastic = cap / kt
    return sign * cap, sign * elastic, cap * (abs(u) - elastic)


@njit(cache=True, inline="always")
def _spring_start(start, c, distance, length, eps, alpha, kappa):
    """Row ``c`` of :func:`contact_start`'s array: ``(k_t, F_n^0)`` of a contact whose
    centre-to-surface ``distance`` is below ``length`` (the overlap's scale), else
    ``(-1, 0)``."""
    if distance >= length:
        start[c, 0] = -1.0
        start[c, 1] = 0.0
        return
    xi0 = 1.0 - distance / length
    start[c, 0] = kappa * repulsive_stiffness(xi0, eps, length, alpha)
    start[c, 1] = repulsive_contact(xi0, eps, length, alpha)[1]


@njit(cache=True)
def contact_start(x0, n_nodes, radii, half_t, bonds, pp, eps_pp, alpha_pp, pw, eps_pw,
                  alpha_pw, kappa, pw_group, n_groups):
    """``(start_pp (P, 2), start_pw (Q, 2))``: every candidate contact's tangential
    stiffness and normal force at the step's start ``x0``, rows ``(k_t, F_n^0)``, or
    ``(-1, 0)`` where the pair does not touch there.

    They are constants of the step (see the module): computed once when a relaxation
    starts, not at every force evaluation.
    """
    start_pp = np.empty((pp.shape[0], 2))
    for c in range(pp.shape[0]):
        p, q = pp[c, 0], pp[c, 1]
        j, k = n_nodes + p, n_nodes + q
        d0x = x0[j, 0] - x0[k, 0]
        d0y = x0[j, 1] - x0[k, 1]
        r0 = np.sqrt(d0x * d0x + d0y * d0y)
        _spring_start(start_pp, c, r0, radii[p] + radii[q], eps_pp[c], alpha_pp, kappa)
    # a disk's contacts with one wall merged: each pair's share of the wall's contact
    every = np.arange(pw.shape[0])
    xi_w, share_w, _carrier = merged_wall_overlaps(x0, n_nodes, radii, half_t, bonds, pw,
                                                   every, pw_group, n_groups)
    start_pw = np.empty((pw.shape[0], 2))
    for c in range(pw.shape[0]):
        if xi_w[c] == 0.0:
            start_pw[c, 0] = -1.0
            start_pw[c, 1] = 0.0
            continue
        rad = radii[pw[c, 0]]
        start_pw[c, 0] = kappa * repulsive_stiffness(xi_w[c], eps_pw[c], rad, alpha_pw) * share_w[c]
        start_pw[c, 1] = repulsive_contact(xi_w[c], eps_pw[c], rad, alpha_pw)[1] * share_w[c]
    return start_pp, start_pw


@njit(cache=True, inline="always")
def disk_wall_friction(x, f, c, j, d_, a, b, s, dx, dy, dist, gap, fn, rot0, radii, half_t,
                       mu_pw, x0, ut_pw, start_pw, update, new_ut_pw):
    """The tangential spring of disk-wall pair ``c`` (disk ``d_`` at row ``j``) whose
    geometry at ``x`` (:func:`multiscale.dem.potentials.disk_wall`: segment a-b,
    parameter ``s``, normal ``(dx, dy)`` of length ``dist``, ``gap``) and normal force
    ``fn`` are given: its forces added to ``f``; returns ``(stored energy, dissipation)``.

    Shared by :func:`friction_forces` and the normal-contact loop of
    :func:`multiscale.ring._kernels.ring_energy_forces`, which has the contact at hand.
    """
    rad = radii[d_]
    kt, fn0 = start_pw[c, 0], start_pw[c, 1]
    if gap >= rad or dist == 0.0 or kt < 0.0:
        if update:
            new_ut_pw[c] = 0.0
        return 0.0, 0.0
    tx, ty = -dy / dist, dx / dist
    ex, ey = x[b, 0] - x[a, 0], x[b, 1] - x[a, 1]
    e0x, e0y = x0[b, 0] - x0[a, 0], x0[b, 1] - x0[a, 1]
    turn = np.arctan2(e0x * ey - e0y * ex, e0x * ex + e0y * ey)
    wx = (1.0 - s) * (x[a, 0] - x0[a, 0]) + s * (x[b, 0] - x0[b, 0])
    wy = (1.0 - s) * (x[a, 1] - x0[a, 1]) + s * (x[b, 1] - x0[b, 1])
    # lever arm: the disk's centre to the wall's face
    arm = gap / rad
    du = ((x[j, 0] - x0[j, 0] - wx) * tx + (x[j, 1] - x0[j, 1] - wy) * ty
          - arm * (_arc(x, rot0, d_) - _arc(x0, rot0, d_)) - half_t * turn)
    ft, elastic, lost = _coulomb(ut_pw[c] + du, kt, mu_pw * min(fn, fn0))
    add_wall_force(f, j, f, a, b, s, -ft * tx, -ft * ty)
    _add_arc(f, rot0, d_, arm * ft)
    # the force acts on the wall's face, t/2 off its centre-line: a couple ft t/2 on the
    # segment, d(turn)/dx_b = (-e_y, e_x) / |e|^2
    m = ft * half_t / (ex * ex + ey * ey)
    f[b, 0] -= m * ey
    f[b, 1] += m * ex
    f[a, 0] += m * ey
    f[a, 1] -= m * ex
    if update:
        new_ut_pw[c] = elastic
    return 0.5 * kt * elastic * elastic, lost


@njit(cache=True, inline="always")
def disk_disk_friction(x, f, c, j, k, p, q, dx, dy, r, sigma, fn, rot0, mu_pp, x0, ut_pp,
                       start_pp, update, new_ut_pp):
    """The tangential spring of disk pair ``c`` (disks ``p``, ``q`` at rows ``j``, ``k``,
    touching: centres ``(dx, dy)`` apart, at the distance ``r < sigma``, normal force
    ``fn``): its forces added to ``f``; returns ``(stored energy, dissipation)``.

    Shared by :func:`friction_forces` and the normal-contact loop of
    :func:`multiscale.ring._kernels.ring_energy_forces`, which has the contact at hand.
    """
    # the spring's stiffness and limit from the step's start (see the module)
    kt, fn0 = start_pp[c, 0], start_pp[c, 1]
    if r == 0.0 or kt < 0.0:
        if update:
            new_ut_pp[c] = 0.0
        return 0.0, 0.0
    tx, ty = -dy / r, dx / r
    # lever arms R r / sigma: they add up to the distance of the centres
    arm = r / sigma
    du = ((x[j, 0] - x0[j, 0] - x[k, 0] + x0[k, 0]) * tx
          + (x[j, 1] - x0[j, 1] - x[k, 1] + x0[k, 1]) * ty
          - arm * (_arc(x, rot0, p) - _arc(x0, rot0, p))
          - arm * (_arc(x, rot0, q) - _arc(x0, rot0, q)))
    ft, elastic, lost = _coulomb(ut_pp[c] + du, kt, mu_pp * min(fn, fn0))
    f[j, 0] -= ft * tx
    f[j, 1] -= ft * ty
    f[k, 0] += ft * tx
    f[k, 1] += ft * ty
    _add_arc(f, rot0, p, arm * ft)
    _add_arc(f, rot0, q, arm * ft)
    if update:
        new_ut_pp[c] = elastic
    return 0.5 * kt * elastic * elastic, lost


@njit(cache=True)
def friction_forces(x, f, n_nodes, rot0, radii, half_t, bonds, pp, eps_pp, alpha_pp,
                    pw, pw_live, eps_pw, alpha_pw, mu_pp, mu_pw, kappa, x0, ut_pp, ut_pw,
                    sub_cap, sub_k, anchor, start_pp, start_pw, contacts, update, new_ut_pp,
                    new_ut_pw, new_anchor, pw_group, n_groups):
    """Friction forces at ``x`` added to ``f``; returns ``(stored energy, dissipation)``.

    Parameters
    ----------
    x, f : (rows, 2)
        State and forces (wall nodes, disk centres, then arc coordinates from row
        ``rot0``; ``rot0 = -1``: the disks do not turn).
    radii, half_t, bonds, pp, eps_pp, alpha_pp, pw, pw_live, eps_pw, alpha_pw
        The normal contacts, as in :func:`multiscale.ring._kernels.ring_energy_forces`
        (the disk-wall pairs of ``pw_live`` only: with ``update``, give all of them).
    mu_pp, mu_pw, kappa : float
        Friction coefficients and ``k_t / k_n``.
    x0 : (rows, 2)
        The state at the start of the step, where ``ut_pp`` (P,), ``ut_pw`` (Q,) and
        ``anchor`` (rows, 2) (the substrate springs' elongations) hold.
    sub_cap, sub_k : (rows, 2)
        The substrate's Coulomb force and stick stiffness per coordinate (0: none).
    start_pp, start_pw : (P, 2), (Q, 2)
        :func:`contact_start` at ``x0``.
    contacts : bool
        Include the contacts' springs (False: the substrate's drag only; the caller's
        contact loops add them with :func:`disk_disk_friction` and
        :func:`disk_wall_friction`).
    update : bool
        Write the elastic elongations at ``x`` into ``new_ut_pp``, ``new_ut_pw``,
        ``new_anchor`` (the history of the next step).
    pw_group, n_groups
        The disk-wall pairs' ``(disk, wall)`` index
        (:func:`multiscale.ring._wall_contact.merged_wall_overlaps`).
    """
    stored = 0.0
    dissipated = 0.0
    if mu_pp > 0.0 and contacts:
        for c in range(pp.shape[0]):
            p, q = pp[c, 0], pp[c, 1]
            j, k = n_nodes + p, n_nodes + q
            dx = x[j, 0] - x[k, 0]
            dy = x[j, 1] - x[k, 1]
            sigma = radii[p] + radii[q]
            r2 = dx * dx + dy * dy
            if r2 >= sigma * sigma:
                if update:
                    new_ut_pp[c] = 0.0
                continue
            r = np.sqrt(r2)
            fn = repulsive_contact(1.0 - r / sigma, eps_pp[c], sigma, alpha_pp)[1]
            e, lost = disk_disk_friction(x, f, c, j, k, p, q, dx, dy, r, sigma, fn, rot0,
                                         mu_pp, x0, ut_pp, start_pp, update, new_ut_pp)
            stored += e
            dissipated += lost
    if mu_pw > 0.0 and contacts:
        xi_w, share_w, _carrier = merged_wall_overlaps(x, n_nodes, radii, half_t, bonds, pw,
                                                       pw_live, pw_group, n_groups)
        for t in range(pw_live.shape[0]):
            c = pw_live[t]
            d_ = pw[c, 0]
            j = n_nodes + d_
            a, b, s, dx, dy, dist, gap = disk_wall(x, j, x, bonds, pw[c, 1], half_t)
            rad = radii[d_]
            fn = 0.0
            if xi_w[t] > 0.0:
                fn = repulsive_contact(xi_w[t], eps_pw[c], rad, alpha_pw)[1] * share_w[t]
            e, lost = disk_wall_friction(x, f, c, j, d_, a, b, s, dx, dy, dist, gap, fn, rot0,
                                         radii, half_t, mu_pw, x0, ut_pw, start_pw, update,
                                         new_ut_pw)
            stored += e
            dissipated += lost
    for i in range(sub_cap.shape[0]):
        if sub_cap[i, 0] == 0.0 and sub_cap[i, 1] == 0.0:
            if update:
                new_anchor[i, 0] = 0.0
                new_anchor[i, 1] = 0.0
            continue
        ux = anchor[i, 0] + x[i, 0] - x0[i, 0]
        uy = anchor[i, 1] + x[i, 1] - x0[i, 1]
        if rot0 >= 0 and i >= rot0:
            # arc coordinates of two disks: each column its own scalar spring
            for col in range(2):
                if sub_cap[i, col] == 0.0:
                    if update:
                        new_anchor[i, col] = 0.0
                    continue
                u = ux if col == 0 else uy
                ft, elastic, lost = _coulomb(u, sub_k[i, col], sub_cap[i, col])
                f[i, col] -= ft
                stored += 0.5 * sub_k[i, col] * elastic * elastic
                dissipated += lost
                if update:
                    new_anchor[i, col] = elastic
            continue
        # a point on the sheet: isotropic Coulomb drag
        kt, cap = sub_k[i, 0], sub_cap[i, 0]
        norm = np.sqrt(ux * ux + uy * uy)
        scale, lost = 1.0, 0.0
        if kt * norm > cap:
            scale = cap / (kt * norm)
            lost = cap * (norm - cap / kt)
        f[i, 0] -= kt * scale * ux
        f[i, 1] -= kt * scale * uy
        stored += 0.5 * kt * scale * scale * (ux * ux + uy * uy)
        dissipated += lost
        if update:
            new_anchor[i, 0] = scale * ux
            new_anchor[i, 1] = scale * uy
    return stored, dissipated
