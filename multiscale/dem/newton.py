r"""The Hessian of disks among fixed walls, and Newton's method on a settled network.

For a pair potential :math:`U(r)` the 2x2 block of disks j, k is

.. math::  H_{jk} = -\Big[U''\,\hat n\hat n^T + \frac{U'}{r}(I - \hat n\hat n^T)\Big],
           \qquad H_{jj} = H_{kk} = -H_{jk}.

A disk pressed on a segment's interior sees a flat wall (distance linear in x):
:math:`U''\,\hat n\hat n^T`; on an end point the wall acts like a fixed disk.
The second term is negative for repulsive contacts (:math:`U' < 0`): the
"pre-stress" that can make a packing unstable.

Near jamming the energy landscape is soft and FIRE creeps (critical slowing
down). Once the contact network has settled, the minimum of the energy of that
network is found by Newton's method in a few iterations; a step that changes the
network, or a negative curvature, hands back to FIRE.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from multiscale.dem.contacts import Potential, Walls, accumulate, overlap_mask, prepare_system
from multiscale.dem.fire import max_force
from multiscale.dem.potentials import (
    disk_wall,
    repulsive_force,
    repulsive_stiffness,
)

__all__ = ["hessian", "hessian_kernel", "newton_polish"]


@njit(cache=True)
def _add_block(h, i, j, sign, stiff, tension_over_r, nx, ny):
    for a in range(2):
        na = nx if a == 0 else ny
        for b in range(2):
            nb = nx if b == 0 else ny
            delta = 1.0 if a == b else 0.0
            h[2 * i + a, 2 * j + b] += sign * (stiff * na * nb + tension_over_r * (delta - na * nb))


@njit(cache=True)
def hessian_kernel(pos, radii, nodes, segments, half_thickness, pp, pw, eps_pp, eps_pb, alpha):
    """Hessian of the contact energy with respect to the disk positions, (2n, 2n)."""
    n = pos.shape[0]
    h = np.zeros((2 * n, 2 * n))
    for c in range(pp.shape[0]):
        j, k = pp[c, 0], pp[c, 1]
        dx = pos[j, 0] - pos[k, 0]
        dy = pos[j, 1] - pos[k, 1]
        sigma = radii[j] + radii[k]
        r = np.sqrt(dx * dx + dy * dy)
        if r >= sigma or r == 0.0:
            continue
        xi = 1.0 - r / sigma
        stiff = repulsive_stiffness(xi, eps_pp, sigma, alpha)
        t = -repulsive_force(xi, eps_pp, sigma, alpha) / r  # U'/r
        nx, ny = dx / r, dy / r
        _add_block(h, j, j, 1.0, stiff, t, nx, ny)
        _add_block(h, k, k, 1.0, stiff, t, nx, ny)
        _add_block(h, j, k, -1.0, stiff, t, nx, ny)
        _add_block(h, k, j, -1.0, stiff, t, nx, ny)
    for c in range(pw.shape[0]):
        j, w = pw[c, 0], pw[c, 1]
        a, b, s, dx, dy, dist, gap = disk_wall(pos, j, nodes, segments, w, half_thickness)
        if gap >= radii[j] or dist == 0.0:
            continue
        xi = 1.0 - gap / radii[j]
        stiff = repulsive_stiffness(xi, eps_pb, radii[j], alpha)
        t = 0.0
        if s <= 0.0 or s >= 1.0:  # an end point: curvature of the distance
            t = -repulsive_force(xi, eps_pb, radii[j], alpha) / dist
        _add_block(h, j, j, 1.0, stiff, t, dx / dist, dy / dist)
    return h


def hessian(positions, radii, walls: Walls | None, potential: Potential, pp_pairs=None,
            pw_pairs=None) -> np.ndarray:
    """Hessian of the contact energy with respect to the disk positions, (2n, 2n).

    Rows and columns are ordered ``x0, y0, x1, y1, ...``; walls are fixed.
    """
    pos, radii, walls, pp, pw = prepare_system(positions, radii, walls, pp_pairs, pw_pairs)
    return hessian_kernel(pos, radii, walls.nodes, walls.segments, 0.5 * walls.thickness, pp,
                          pw, potential.eps_pp, potential.eps_pb, potential.alpha)


@njit(cache=True)
def newton_polish(pos, radii, nodes, segments, half_thickness, pp, pw, alpha, ftol,
                  start_ftol, forces, max_iter=25):
    """Newton's method on the current contact network (eps = 1), in place.

    Succeeds (returns ``(True, iterations)``) when the largest force falls below
    ``ftol`` with the same set of overlapping pairs as at the start, and the
    Hessian has no negative curvature. Otherwise returns ``(False, iterations)``
    and the caller keeps its own copy of the start.
    """
    n = pos.shape[0]
    f_node = np.zeros_like(nodes)
    network = overlap_mask(pos, radii, nodes, segments, half_thickness, pp, pw)
    flat = np.empty(2 * n)
    for it in range(max_iter):
        forces[:] = 0.0
        accumulate(pos, forces, radii, nodes, segments, half_thickness, pp, pw, 1.0, 1.0, alpha,
                   f_node)
        fmax = max_force(forces)
        if fmax < ftol:
            return True, it
        if it > 0 and fmax > 10.0 * start_ftol:
            return False, it  # diverging
        h = hessian_kernel(pos, radii, nodes, segments, half_thickness, pp, pw, 1.0, 1.0,
                           alpha)
        lam, vec = np.linalg.eigh(h)
        scale = max(abs(lam[-1]), 1e-300)
        if lam[0] < -1e-9 * scale:
            return False, it  # negative curvature: not a minimum of this network
        for i in range(n):
            flat[2 * i] = forces[i, 0]
            flat[2 * i + 1] = forces[i, 1]
        step = np.zeros(2 * n)
        for m in range(2 * n):
            proj = 0.0
            for i in range(2 * n):
                proj += vec[i, m] * flat[i]
            if lam[m] > 1e-12 * scale:
                for i in range(2 * n):
                    step[i] += proj / lam[m] * vec[i, m]
            elif abs(proj) > ftol:
                return False, it  # a force along a zero mode: Newton cannot resolve it
        for i in range(n):
            pos[i, 0] += step[2 * i]
            pos[i, 1] += step[2 * i + 1]
        now = overlap_mask(pos, radii, nodes, segments, half_thickness, pp, pw)
        for c in range(network.size):
            if now[c] != network[c]:
                return False, it + 1
    forces[:] = 0.0
    accumulate(pos, forces, radii, nodes, segments, half_thickness, pp, pw, 1.0, 1.0, alpha,
                   f_node)
    return max_force(forces) < ftol, max_iter
