"""Wall-wall contact: forces are minus the gradient, Newton's third law, exclusions."""

import numpy as np

from multiscale.ring._wall_contact import closest_node_segment, wall_contact_energy, wall_pairs


def _two_walls(gap):
    """Two straight 3-segment walls, parallel, their centre-lines ``gap`` apart (offset)."""
    x = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [3.0, 0.0],
                  [0.3, gap], [1.3, gap + 0.05], [2.3, gap - 0.03], [3.3, gap]])
    bonds = np.array([[0, 1], [1, 2], [2, 3], [4, 5], [5, 6], [6, 7]])
    offsets = np.array([0, 1, 3, 5, 6, 7, 9, 11, 12])
    neigh = np.array([1, 0, 2, 1, 3, 2, 5, 4, 6, 5, 7, 6])
    return x, bonds, offsets, neigh


def _energy_forces(x, bonds, offsets, neigh, t=0.5, k=100.0):
    pairs = wall_pairs(x, bonds, offsets, neigh, t + 0.5)
    f = np.zeros_like(x)
    return wall_contact_energy(x, pairs, bonds, t, k, f), f, pairs


def test_forces_are_minus_the_gradient_and_balance():
    x, bonds, offsets, neigh = _two_walls(0.4)
    u, f, pairs = _energy_forces(x, bonds, offsets, neigh)
    assert u > 0 and len(pairs) > 0
    # no pair within one wall: its nodes are all joined to the segment's ends or farther
    assert all((p[0] < 4) != (bonds[p[1], 0] < 4) for p in pairs)
    h = 1e-7
    for i in range(len(x)):
        for a in range(2):
            xp, xm = x.copy(), x.copy()
            xp[i, a] += h
            xm[i, a] -= h
            up = _energy_forces(xp, bonds, offsets, neigh)[0]
            um = _energy_forces(xm, bonds, offsets, neigh)[0]
            assert abs(-(up - um) / (2 * h) - f[i, a]) < 1e-5 * (1 + abs(f[i, a]))
    np.testing.assert_allclose(f.sum(axis=0), 0.0, atol=1e-10)
    torque = np.sum(x[:, 0] * f[:, 1] - x[:, 1] * f[:, 0])
    assert abs(torque) < 1e-9


def test_walls_apart_do_not_interact_and_the_closest_pair_is_found():
    x, bonds, offsets, neigh = _two_walls(2.0)
    u, f, _ = _energy_forces(x, bonds, offsets, neigh)
    assert u == 0.0 and not f.any()
    i, s, d = closest_node_segment(x, bonds, offsets, neigh)
    assert 1.9 < d < 2.1 and (i >= 4) != (bonds[s, 0] >= 4)
