"""Contact potentials: forces are minus the gradient, Newton's third law, U >= 0."""

import numpy as np
import pytest

from multiscale.dem import Potential, Walls, contacts, energy, energy_and_forces

from .conftest import random_system

ALPHAS = [2.0, 2.5]


def numerical_gradient(fun, x, h=1e-6):
    g = np.zeros_like(x)
    for idx in np.ndindex(x.shape):
        xp, xm = x.copy(), x.copy()
        xp[idx] += h
        xm[idx] -= h
        g[idx] = (fun(xp) - fun(xm)) / (2 * h)
    return g


@pytest.mark.parametrize("alpha", ALPHAS)
@pytest.mark.parametrize("seed", range(6))
def test_disk_forces_are_minus_the_gradient(alpha, seed):
    pos, radii, walls = random_system(seed)
    pot = Potential(eps_pp=1.3, eps_pb=0.7, alpha=alpha)
    ef = energy_and_forces(pos, radii, walls, pot)
    assert ef.energy > 0  # the random systems do overlap
    grad = numerical_gradient(lambda x: energy(x, radii, walls, pot), pos)
    np.testing.assert_allclose(ef.disk_forces, -grad, rtol=1e-6, atol=1e-8)


@pytest.mark.parametrize("alpha", ALPHAS)
@pytest.mark.parametrize("seed", range(6))
def test_wall_node_forces_are_minus_the_gradient(alpha, seed):
    pos, radii, walls = random_system(seed)
    pot = Potential(eps_pp=1.0, eps_pb=2.0, alpha=alpha)
    ef = energy_and_forces(pos, radii, walls, pot)
    grad = numerical_gradient(lambda n: energy(pos, radii, walls.moved(n), pot), walls.nodes)
    np.testing.assert_allclose(ef.node_forces, -grad, rtol=1e-6, atol=1e-8)


@pytest.mark.parametrize("alpha", ALPHAS)
@pytest.mark.parametrize("seed", range(6))
def test_newton_third_law_no_net_force_or_torque(alpha, seed):
    pos, radii, walls = random_system(seed)
    ef = energy_and_forces(pos, radii, walls, Potential(alpha=alpha))
    total = ef.disk_forces.sum(axis=0) + ef.node_forces.sum(axis=0)
    scale = np.abs(ef.disk_forces).max()
    np.testing.assert_allclose(total, 0.0, atol=1e-12 * scale)

    def torque(x, f):
        return np.sum(x[:, 0] * f[:, 1] - x[:, 1] * f[:, 0])

    net = torque(pos, ef.disk_forces) + torque(walls.nodes, ef.node_forces)
    assert abs(net) < 1e-11 * scale * 10


def test_pair_energy_and_force_closed_form():
    pot = Potential(eps_pp=3.0, eps_pb=1.0, alpha=2.5)
    pos = np.array([[0.0, 0.0], [1.5, 0.0]])
    radii = np.array([1.0, 0.8])
    xi = 1 - 1.5 / 1.8
    ef = energy_and_forces(pos, radii, None, pot)
    assert ef.energy == pytest.approx(3.0 / 2.5 * xi**2.5)
    np.testing.assert_allclose(ef.disk_forces[1], [3.0 / 1.8 * xi**1.5, 0.0])
    np.testing.assert_allclose(ef.disk_forces[0], -ef.disk_forces[1])


def test_wall_energy_counts_from_the_face():
    pot = Potential(eps_pp=1.0, eps_pb=2.0, alpha=2.0)
    walls = Walls([[-5.0, 0.0], [5.0, 0.0]], [[0, 1]], thickness=0.4)
    radius, y = 1.0, 1.0  # centre 1.0 above the centre-line, 0.8 above the face
    ef = energy_and_forces([[0.3, y]], [radius], walls, pot)
    xi = 1 - 0.8 / radius
    assert ef.energy == pytest.approx(2.0 / 2 * xi**2)
    np.testing.assert_allclose(ef.disk_forces[0], [0.0, 2.0 * xi], atol=1e-14)
    # the reaction is shared by the segment's nodes by the lever rule
    s = (0.3 + 5.0) / 10.0
    np.testing.assert_allclose(ef.node_forces, [[0.0, -(1 - s) * 2.0 * xi], [0.0, -s * 2.0 * xi]],
                               atol=1e-14)


@pytest.mark.parametrize("alpha", ALPHAS)
def test_energy_nonnegative_and_zero_without_overlap(alpha):
    rng = np.random.default_rng(7)
    pot = Potential(alpha=alpha)
    walls = Walls([[0, 0], [100, 0], [100, 100], [0, 100]], [[0, 1], [1, 2], [2, 3], [3, 0]], 1.0)
    for _ in range(50):
        pos = rng.uniform(0, 100, (8, 2))
        radii = rng.uniform(0.5, 20, 8)
        assert energy(pos, radii, walls, pot) >= 0.0
    # a square lattice of disks that just do not touch, away from the walls
    g = np.arange(4) * 10.0 + 20.0
    pos = np.stack(np.meshgrid(g, g), axis=-1).reshape(-1, 2)
    radii = np.full(16, 4.999)
    ef = energy_and_forces(pos, radii, walls, pot)
    assert ef.energy == 0.0
    assert not ef.disk_forces.any() and not ef.node_forces.any()
    c = contacts(pos, radii, walls, pot)
    assert len(c.pp_pairs) == 0 and len(c.pw_pairs) == 0


def test_contacts_agree_with_energy_and_forces(system):
    pos, radii, walls = system(3)
    pot = Potential(eps_pp=1.0, eps_pb=1.5, alpha=2.5)
    c = contacts(pos, radii, walls, pot)
    ef = energy_and_forces(pos, radii, walls, pot)
    assert c.energy == pytest.approx(ef.energy, rel=1e-12)
    f = np.zeros_like(pos)
    np.add.at(f, c.pp_pairs[:, 0], c.pp_forces[:, None] * c.pp_normals)
    np.add.at(f, c.pp_pairs[:, 1], -c.pp_forces[:, None] * c.pp_normals)
    np.add.at(f, c.pw_pairs[:, 0], c.pw_forces[:, None] * c.pw_normals)
    np.testing.assert_allclose(f, ef.disk_forces, atol=1e-12)
    # contact points lie on the wall faces, at the gap from the centres (signed: a
    # centre inside a wall's thickness has a negative gap)
    arm = pos[c.pw_pairs[:, 0]] - c.pw_points
    np.testing.assert_allclose(arm, c.pw_gaps[:, None] * c.pw_normals, atol=1e-12)
    face = c.pw_points + 0.5 * walls.thickness * (-c.pw_normals)
    seg = walls.segments[c.pw_pairs[:, 1]]
    a, b = walls.nodes[seg[:, 0]], walls.nodes[seg[:, 1]]
    s = c.pw_segment_parameters[:, None]
    np.testing.assert_allclose(face, a + s * (b - a), atol=1e-12)
    assert c.coordination().sum() == 2 * len(c.pp_pairs) + len(c.pw_pairs)


def test_candidate_pairs_restrict_the_interactions(system):
    pos, radii, walls = system(1)
    pot = Potential()
    none = energy_and_forces(pos, radii, walls, pot, pp_pairs=np.zeros((0, 2), int),
                             pw_pairs=np.zeros((0, 2), int))
    assert none.energy == 0.0


def test_mismatched_radii_raise():
    from multiscale import ParameterError

    with pytest.raises(ParameterError, match="radii"):
        energy(np.zeros((3, 2)), [1.0, 1.0], None, Potential())
    with pytest.raises(ParameterError, match="alpha"):
        Potential(alpha=1.0)
    with pytest.raises(ParameterError, match="eps_pp"):
        Potential(eps_pp=float("nan"))
