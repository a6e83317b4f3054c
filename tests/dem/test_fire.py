"""FIRE 2.0: known minima, honesty about convergence, energy decrease."""

import subprocess
import sys

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from multiscale import ParameterError
from multiscale.dem import (
    FireParams,
    Potential,
    Walls,
    energy,
    energy_and_forces,
    minimize,
    natural_time_step,
    relax_disks,
)
from multiscale.geometry import Cell

TRIANGLE = Cell.from_vertices([[0, 0], [10, 0], [5, 5 * np.sqrt(3)]], wall_thickness=0.4)


def test_disk_squeezed_between_two_walls():
    gap, t, radius = 3.0, 0.5, 1.7  # faces 3.0 - 0.5 = 2.5 apart, the disk is 3.4 wide
    walls = Walls([[-20, 0], [20, 0], [20, gap], [-20, gap]], [[0, 1], [2, 3]], t)
    pot = Potential(eps_pb=2.0)
    res = relax_disks([[0.5, 0.6]], [radius], walls, pot, force_tolerance=1e-12)
    assert res.converged and res.reason == "converged"
    assert res.max_force < 1e-12
    assert res.positions[0, 1] == pytest.approx(gap / 2, abs=1e-11)
    xi = 1 - (gap / 2 - t / 2) / radius
    assert res.energy == pytest.approx(2 * 2.0 / 2 * xi**2, rel=1e-12)


def _triangle_system():
    walls = Walls.of_cell(TRIANGLE)
    radii = np.full(3, 2.0)
    rng = np.random.default_rng(1)
    start = TRIANGLE.centerline.centroid + rng.normal(0.0, 0.5, (3, 2))
    return walls, radii, start


def test_three_disks_in_a_triangle_reach_the_symmetric_minimum():
    walls, radii, start = _triangle_system()
    pot = Potential(eps_pp=1.0, eps_pb=1.0)
    res = relax_disks(start, radii, walls, pot, force_tolerance=1e-12)
    assert res.converged
    c = TRIANGLE.centerline.centroid
    corners = TRIANGLE.centerline.vertices
    directions = (corners - c) / np.linalg.norm(corners - c, axis=1, keepdims=True)

    def symmetric_energy(rho):
        return energy(c + rho * directions, radii, walls, pot)

    best = minimize_scalar(symmetric_energy, bounds=(0.0, 3.0), method="bounded",
                           options={"xatol": 1e-12})
    # match each relaxed disk to its corner
    order = np.argmax(directions @ (res.positions - c).T, axis=1)
    np.testing.assert_allclose(res.positions[order], c + best.x * directions, atol=1e-7)
    assert res.energy == pytest.approx(best.fun, rel=1e-10)


def test_compiled_loop_matches_the_reference_driver():
    walls, radii, start = _triangle_system()
    pot = Potential(eps_pp=1.0, eps_pb=0.5, alpha=2.5)
    dt = 0.1 * natural_time_step(radii, pot)

    def ef(x):
        r = energy_and_forces(x, radii, walls, pot)
        return r.energy, r.disk_forces

    ref = minimize(ef, start, FireParams(dt=dt), force_tolerance=1e-11, max_steps=10_000)
    fast = relax_disks(start, radii, walls, pot, FireParams(dt=0.1), force_tolerance=1e-11)
    assert ref.converged and fast.converged
    # the same algorithm, step by step: the same numbers
    assert ref.n_steps == fast.n_steps
    assert np.array_equal(fast.positions, ref.positions)
    assert ref.energy == fast.energy


def test_energy_decreases_in_the_sense_fire_guarantees():
    """Every uphill step is undone (half step back, v = 0): the energies at these
    restarts fall monotonically, no state is above the start, and the end is lowest
    of the restarts."""
    walls, radii, start = _triangle_system()
    pot = Potential()
    dt = 0.1 * natural_time_step(radii, pot)
    states = []

    def ef(x):
        r = energy_and_forces(x, radii, walls, pot)
        return r.energy, r.disk_forces

    res = minimize(ef, start, FireParams(dt=dt), force_tolerance=1e-12,
                   callback=lambda s: states.append((s.energy, s.n_negative)))
    assert res.converged
    u = np.array([e for e, _ in states])
    restarts = np.array([e for e, neg in states if neg > 0])
    assert len(restarts) >= 2
    assert np.all(np.diff(restarts) <= 1e-14 * u[0])
    assert np.all(u <= u[0])
    assert res.energy <= restarts.min() + 1e-14


def test_too_few_steps_is_reported_as_not_converged():
    walls, radii, start = _triangle_system()
    res = relax_disks(start, radii, walls, Potential(), max_steps=10, force_tolerance=1e-12)
    assert not res.converged
    assert res.reason == "max_steps"
    assert res.n_steps == 10
    assert res.max_force >= 1e-12


def test_generic_minimize_on_an_anisotropic_quadratic():
    k = np.array([1.0, 30.0, 0.05])
    target = np.array([[1.0], [-2.0], [0.5]])

    def ef(x):
        d = x - target
        return 0.5 * float(np.sum(k[:, None] * d**2)), -k[:, None] * d

    res = minimize(ef, np.zeros((3, 1)), FireParams(dt=0.05), force_tolerance=1e-12)
    assert res.converged
    np.testing.assert_allclose(res.positions, target, atol=1e-10 / k.min())


@pytest.mark.parametrize("kwargs", [{"dt": -1.0}, {"f_inc": 0.9}, {"dt_min_factor": 2.0},
                                    {"n_delay": -1}, {"alpha_start": float("nan")}])
def test_bad_fire_parameters_raise(kwargs):
    with pytest.raises(ParameterError):
        FireParams(**kwargs)


def test_compiled_drivers_are_cached_on_disk_for_the_next_process():
    """The shared FIRE loop is inlined into one cached driver per system: a second
    process loads the relaxation, the jamming and the ring from numba's cache."""
    code = (
        "import numpy as np\n"
        "from multiscale.dem import Potential, relax_disks\n"
        "from multiscale.dem.relax import relax_kernel\n"
        "from multiscale.dem._jamming_kernel import jam_trial\n"
        "from multiscale.dem.jamming import jam\n"
        "from multiscale.geometry import Ring\n"
        "from multiscale.ring import _kernels\n"
        "from multiscale.ring.loads import Load, kernel_load\n"
        "from multiscale.ring.model import RingModel\n"
        "relax_disks(np.array([[0.0, 0.0], [1.5, 0.0]]), [1.0, 1.0], None, Potential())\n"
        "jam(Ring().cell, 2, seed=0)\n"
        "model = RingModel.build(Ring(), 'disk:44')\n"
        "model.relax(model.initial_state(), kernel_load(model, Load(pressure_mpa=0.01)))\n"
        "for d in (relax_kernel, jam_trial, _kernels.ring_fire):\n"
        "    print(sum(d.stats.cache_hits.values()), sum(d.stats.cache_misses.values()))\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True, capture_output=True)
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True,
                         text=True).stdout.split()
    counts = np.array(out, dtype=int).reshape(3, 2)
    assert np.all(counts[:, 0] >= 1), counts
    assert np.all(counts[:, 1] == 0), counts


def test_the_compiled_loop_run_in_chunks_is_the_loop_run_at_once():
    """The FireScalars record carries the whole FIRE state between calls (the ring
    model relaxes in chunks and checks the state in between)."""
    from multiscale.dem.contacts import disk_system, prepare_system
    from multiscale.dem.fire import CONVERGED, MAX_STEPS
    from multiscale.dem.relax import relax_kernel

    walls, radii, start = _triangle_system()
    pot = Potential(alpha=2.5)
    pos, radii, walls, pp, pw = prepare_system(start, radii, walls, None, None)
    system = disk_system(radii, walls, pot, pp, pw)
    params = FireParams()
    dt = params.dt * natural_time_step(radii, pot)

    def run(chunk):
        x, v, f = pos.copy(), np.zeros_like(pos), np.zeros_like(pos)
        scalars, steps = params.initial_scalars(dt), 0
        while True:
            r = relax_kernel(system, x, v, f, scalars, params.kernel_params(), 1e-12, chunk)
            scalars, steps = r.scalars, steps + r.n_steps
            if r.status != MAX_STEPS:
                assert r.status == CONVERGED
                return x, f, steps, scalars

    x1, f1, n1, s1 = run(10**6)
    x7, f7, n7, s7 = run(7)
    assert n1 == n7 == s1.n_steps == s7.n_steps > 7
    assert np.array_equal(x1, x7) and np.array_equal(f1, f7)
    assert s1 == s7
