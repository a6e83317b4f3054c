r"""Wall-wall contact of the ring's beams: node to segment, walls of thickness t.

A wall is the set of points within ``t/2`` of its centre-line; two walls touch when
a node of one comes closer than ``t`` to a segment of the other. Each such pair
(node i, segment a-b), with d the distance from node i to its closest point
:math:`c = x_a + s (x_b - x_a)` on the segment, carries the penalty

.. math::

    U = \tfrac12 k_{ww} (t - d)^2 \quad (d < t),

a linear spring on the overlap of the two faces, with the force
:math:`k_{ww} (t - d)` on the node along :math:`(x_i - c)/d` and its reaction shared
by the segment's nodes by the lever rule (``1 - s`` and ``s``): Newton's third law
holds pair by pair, and the forces are minus the gradient of U (s is the minimiser
of the distance, so its variation does not enter to first order). This is the
classical node-to-segment penalty of contact mechanics (Wriggers, *Computational
Contact Mechanics*, 2006, ch. 4) applied to beam centre-lines.

Pairs are excluded where the node is an end of the segment or joined to one by a
segment (the hinge and the beam's own neighbours): those walls meet by design.
Candidates are listed within a cutoff ``t + skin`` and the list is rebuilt when a
node has moved by more than ``skin / 2`` since (a Verlet list); the brute-force
build costs O(nodes x segments), milliseconds for the ring.

The disks' contacts with the walls use the same list's skin (:func:`live_disk_walls`):
of a cell's candidate (disk, segment) pairs only those whose gap is within ``R + skin``
are evaluated until a node or disk has moved ``skin / 2``: a point of a segment moves no
more than its ends, so no gap can shrink by more than the skin meanwhile, and the pairs
left out cannot touch (exact).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from multiscale.dem.potentials import add_wall_force, disk_wall

__all__ = ["WALL_MERGE_Q", "closest_node_segment", "live_disk_walls", "merged_wall_overlaps",
           "wall_contact_energy", "wall_pairs"]


@njit(cache=True, inline="always")
def _excluded(i, a, b, offsets, neighbours):
    if i == a or i == b:
        return True
    for t in range(offsets[i], offsets[i + 1]):
        n = neighbours[t]
        if n == a or n == b:
            return True
    return False


@njit(cache=True)
def wall_pairs(x, bonds, offsets, neighbours, cutoff):
    """Candidate ``(node, segment)`` pairs whose distance is below ``cutoff``, (P, 2) int."""
    n_nodes = offsets.shape[0] - 1
    out = np.empty((64, 2), dtype=np.int64)
    m = 0
    for i in range(n_nodes):
        for s in range(bonds.shape[0]):
            a, b = bonds[s, 0], bonds[s, 1]
            if _excluded(i, a, b, offsets, neighbours):
                continue
            # cheap bounding-box rejection before the distance
            lo_x = min(x[a, 0], x[b, 0]) - cutoff
            hi_x = max(x[a, 0], x[b, 0]) + cutoff
            if x[i, 0] < lo_x or x[i, 0] > hi_x:
                continue
            lo_y = min(x[a, 1], x[b, 1]) - cutoff
            hi_y = max(x[a, 1], x[b, 1]) + cutoff
            if x[i, 1] < lo_y or x[i, 1] > hi_y:
                continue
            dist = disk_wall(x, i, x, bonds, s, 0.0)[5]
            if dist < cutoff:
                if m == out.shape[0]:
                    grown = np.empty((2 * m, 2), dtype=np.int64)
                    grown[:m] = out
                    out = grown
                out[m, 0] = i
                out[m, 1] = s
                m += 1
    return out[:m].copy()


@njit(cache=True)
def closest_node_segment(x, bonds, offsets, neighbours):
    """``(node, segment, distance)`` of the closest non-excluded pair (-1, -1, inf if none)."""
    best, bi, bs = np.inf, -1, -1
    n_nodes = offsets.shape[0] - 1
    for i in range(n_nodes):
        for s in range(bonds.shape[0]):
            a, b = bonds[s, 0], bonds[s, 1]
            if _excluded(i, a, b, offsets, neighbours):
                continue
            dist = disk_wall(x, i, x, bonds, s, 0.0)[5]
            if dist < best:
                best, bi, bs = dist, i, s
    return bi, bs, best


@njit(cache=True)
def wall_contact_energy(x, pairs, bonds, thickness, k_ww, f):
    """Energy of the wall-wall contacts of ``pairs``; their forces added to ``f``."""
    energy = 0.0
    for c in range(pairs.shape[0]):
        i, s = pairs[c, 0], pairs[c, 1]
        a, b, t, dx, dy, dist, _ = disk_wall(x, i, x, bonds, s, 0.0)
        overlap = thickness - dist
        if overlap <= 0.0:
            continue
        energy += 0.5 * k_ww * overlap * overlap
        if dist > 0.0:
            g = k_ww * overlap / dist
            add_wall_force(f, i, f, a, b, t, g * dx, g * dy)
    return energy


@njit(cache=True)
def live_disk_walls(x, n_nodes, bonds, pw, radii, half_t, skin):
    """Indices (increasing) of the (disk, segment) pairs of ``pw`` whose gap (disk centre
    to wall face) at ``x`` is below the disk's radius plus ``skin``."""
    out = np.empty(pw.shape[0], dtype=np.int64)
    m = 0
    for c in range(pw.shape[0]):
        d = pw[c, 0]
        gap = disk_wall(x, n_nodes + d, x, bonds, pw[c, 1], half_t)[6]
        if gap < radii[d] + skin:
            out[m] = c
            m += 1
    return out[:m].copy()


#: Exponent of the q-norm in which a disk's overlaps with the segments of one wall add up
#: (:func:`merged_wall_overlaps`): on a wall's node the contact law is over-counted by at
#: most :math:`2^{\alpha/q}` (2.2 % for a linear spring, 2.7 % for Hertz's 2.5), where
#: the two segments' own contacts gave twice the law.
WALL_MERGE_Q = 64.0


@njit(cache=True)
def merged_wall_overlaps(x, n_nodes, radii, half_t, bonds, pw, live, group, n_groups):
    r"""The disk-wall overlaps of the pairs ``pw[live]``, one contact per disk and wall.

    A wall is a chain of segments, and a disk pressed on it near a node between two
    segments overlaps both by nearly the same amount: counted as two contacts, the disk
    feels twice the law there (on a straight wall, or one bent round the disk). The
    overlaps :math:`\xi_i` of a disk with the segments of one wall (``group``: the pairs'
    ``(disk, wall)`` index, ``n_groups`` of them; empty: every pair its own) are one
    contact of overlap

    .. math::

        \xi = \Big(\sum_i \xi_i^{\,q}\Big)^{1/q}, \qquad
        F_i = U'(\xi)\,\frac{\partial\xi}{\partial\xi_i}
            = U'(\xi)\,(\xi_i/\xi)^{q-1}

    (:data:`WALL_MERGE_Q`): exactly the pair's own overlap where only one segment
    touches (bit for bit), smooth where a second starts to touch (its share grows as
    :math:`\xi_i^{q-1}`), and the energy :math:`U(\xi)` is counted once. Keeping only
    the nearest segment would be exact on a straight wall but jumps where the wall bends
    round the disk: FIRE cannot settle on that tie. Walls of different ring bonds (a
    cell's corner) stay separate contacts.

    Returns ``(xi, share, carrier)`` per live pair: the wall's overlap (0: the pair does
    not touch), the pair's share :math:`(\xi_i/\xi)^{q-1}` of the normal force, and
    whether it is the first touching pair of its wall (the one that carries the energy).
    """
    n = live.shape[0]
    own = np.zeros(n)
    xi = np.zeros(n)
    share = np.zeros(n)
    carrier = np.zeros(n, dtype=np.bool_)
    merge = group.shape[0] > 0
    top = np.zeros(n_groups if merge else 0)
    for t in range(n):
        c = live[t]
        d = pw[c, 0]
        gap = disk_wall(x, n_nodes + d, x, bonds, pw[c, 1], half_t)[6]
        if gap < radii[d]:
            own[t] = 1.0 - gap / radii[d]
            if merge and own[t] > top[group[c]]:
                top[group[c]] = own[t]
    if not merge:
        for t in range(n):
            if own[t] > 0.0:
                xi[t] = own[t]
                share[t] = 1.0
                carrier[t] = True
        return xi, share, carrier
    total = np.zeros(n_groups)
    for t in range(n):
        if own[t] > 0.0:
            g = group[live[t]]
            total[g] += (own[t] / top[g]) ** WALL_MERGE_Q
    seen = np.zeros(n_groups, dtype=np.bool_)
    for t in range(n):
        if own[t] > 0.0:
            g = group[live[t]]
            # one touching segment: total is exactly 1, xi the pair's own overlap
            xi[t] = top[g] if total[g] == 1.0 else top[g] * total[g] ** (1.0 / WALL_MERGE_Q)
            share[t] = 1.0 if own[t] == xi[t] else (own[t] / xi[t]) ** (WALL_MERGE_Q - 1.0)
            carrier[t] = not seen[g]
            seen[g] = True
    return xi, share, carrier
