"""Virial stress: hand-computed values, symmetry, strain derivative, mean-stress theorem."""

import numpy as np
import pytest

from multiscale.dem import (
    FireParams,
    Potential,
    Walls,
    contacts,
    energy,
    relax_disks,
    virial_stress,
)
from multiscale.geometry import Cell

from .conftest import random_system


def test_two_overlapping_disks_by_hand():
    eps, r1, r2, dist, area = 2.0, 1.0, 1.5, 2.2, 40.0
    theta = 0.7
    n = np.array([np.cos(theta), np.sin(theta)])
    pos = np.array([[1.0, 1.0], [1.0, 1.0] + dist * n])
    st = virial_stress(contacts(pos, [r1, r2], None, Potential(eps_pp=eps)), area)
    sigma = r1 + r2
    force = eps / sigma * (1 - dist / sigma)  # linear spring, alpha = 2
    np.testing.assert_allclose(st.tensor, force * dist * np.outer(n, n) / area, rtol=1e-12)
    assert st.pressure == pytest.approx(force * dist / (2 * area), rel=1e-12)
    assert st.shear_simple == pytest.approx(-force * dist * n[0] * n[1] / area, rel=1e-12)
    assert st.shear_pure == pytest.approx(force * dist * (n[0] ** 2 - n[1] ** 2) / (2 * area))
    assert not st.particle_wall.any()


def test_disk_pressed_on_a_wall_by_hand():
    eps, radius, t, y, area = 3.0, 2.0, 0.6, 2.0, 25.0
    walls = Walls([[-10.0, 0.0], [10.0, 0.0]], [[0, 1]], thickness=t)
    st = virial_stress(contacts([[1.0, y]], [radius], walls, Potential(eps_pb=eps)), area)
    gap = y - t / 2
    force = eps / radius * (1 - gap / radius)
    np.testing.assert_allclose(st.particle_wall, [[0, 0], [0, force * gap / area]], atol=1e-15)
    assert st.pressure == pytest.approx(force * gap / (2 * area), rel=1e-12)
    assert not st.particle_particle.any()


@pytest.mark.parametrize("seed", range(5))
def test_stress_is_symmetric(seed):
    pos, radii, walls = random_system(seed)
    st = virial_stress(contacts(pos, radii, walls, Potential(alpha=2.5)), 30.0)
    for part in (st.particle_particle, st.particle_wall, st.tensor):
        np.testing.assert_allclose(part, part.T, rtol=1e-12, atol=1e-15)


@pytest.mark.parametrize("seed", range(4))
def test_virial_is_minus_the_strain_derivative_of_the_energy(seed):
    """Sigma_ab = -(1/A) dU/d(eps_ab) under an affine deformation (walls of zero thickness)."""
    pos, radii, walls = random_system(seed, thickness=0.0)
    pot = Potential(eps_pp=1.0, eps_pb=1.7, alpha=2.5)
    area = 50.0
    st = virial_stress(contacts(pos, radii, walls, pot), area)
    h = 1e-6
    derivative = np.zeros((2, 2))
    for a in range(2):
        for b in range(2):
            values = []
            for sign in (1, -1):
                strain = np.eye(2)
                strain[a, b] += sign * h
                values.append(energy(pos @ strain.T, radii, walls.moved(walls.nodes @ strain.T),
                                     pot))
            derivative[a, b] = (values[0] - values[1]) / (2 * h)
    np.testing.assert_allclose(st.tensor, -derivative / area, rtol=1e-6, atol=1e-10)


def test_mean_stress_theorem_on_a_relaxed_packing():
    """In equilibrium, A Sigma = sum over wall contacts of (force on wall) x (contact point)."""
    cell = Cell.from_vertices([[0, 0], [10, 0], [11, 8], [1, 9]], wall_thickness=0.5)
    walls = Walls.of_cell(cell)
    rng = np.random.default_rng(3)
    radii = rng.uniform(1.6, 2.2, 7)
    pos = cell.free_region.centroid + rng.normal(0.0, 1.5, (7, 2))
    pot = Potential()
    res = relax_disks(pos, radii, walls, pot, FireParams(), force_tolerance=1e-13)
    assert res.converged
    c = contacts(res.positions, radii, walls, pot)
    st = virial_stress(c, cell.free_area)
    on_wall = -c.pw_forces[:, None] * c.pw_normals
    boundary = np.einsum("ca,cb->ab", on_wall, c.pw_points) / cell.free_area
    assert st.pressure > 0
    np.testing.assert_allclose(st.tensor, boundary, atol=1e-10 * abs(st.pressure) + 1e-14)


@pytest.mark.parametrize("seed", range(5))
def test_compiled_pressure_is_the_trace_of_the_virial_tensor(seed):
    """virial_pressure (the jamming's) sums |f||r|; the tensor's half trace sums
    f_a r_a: for central forces they agree to round-off."""
    from multiscale.dem.contacts import disk_system, prepare_system
    from multiscale.dem.stress import virial_pressure

    pos, radii, walls = random_system(seed)
    pot = Potential(eps_pp=1.3, eps_pb=0.6, alpha=2.5)
    area = 30.0
    st = virial_stress(contacts(pos, radii, walls, pot), area)
    assert st.pressure > 0.0
    p, r, w, pp, pw = prepare_system(pos, radii, walls, None, None)
    assert virial_pressure(p, disk_system(r, w, pot, pp, pw), area) == pytest.approx(
        st.pressure, rel=1e-13)
