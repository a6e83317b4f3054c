"""Physics of the ring under load: floppy modes, a hand-calculated B, cord = pressure,
work = energy, collapse detection, and G linear in P at a fixed network."""

import math

import numpy as np
import pytest

from multiscale.errors import RingCollapseError
from multiscale.geometry import Ring
from multiscale.ring import (
    Load,
    ShearSetup,
    Stiffness,
    bulk_loads,
    kernel_load,
    quasi_static,
    shear_loads,
)

from .conftest import build_ideal


def zero_modes(h):
    ev = np.linalg.eigvalsh(h)
    return int(np.sum(np.abs(ev) < 1e-8 * ev.max())), ev


@pytest.mark.parametrize("ring", [Ring(), Ring(n_cells=6, outer_segments=1),
                                  Ring(n_cells=8, outer_segments=2)])
def test_empty_free_hinge_ring_has_the_floppy_modes_of_the_rigidity_matrix(ring):
    model = build_ideal(ring, "empty", Stiffness.default(k_theta_nmm_per_rad=0.0))
    n, _ = zero_modes(model.stiffness_matrix(model.initial_state()))
    assert n == ring.zero_modes
    if ring == Ring():
        assert n - 3 == 45


def test_hinge_springs_leave_only_the_rigid_body_modes():
    ring = Ring(n_cells=8, outer_segments=2)
    model = build_ideal(ring, "empty", Stiffness.default(k_theta_nmm_per_rad=100.0))
    n, _ = zero_modes(model.stiffness_matrix(model.initial_state()))
    assert n == 3


def test_free_hinge_ring_has_no_stiffness_against_cavity_collapse():
    """Floppy modes keep every bond length and (to second order) shrink the cavity:
    under any pressure the free-hinge ring is unstable (negative curvature of the total
    potential) and, from a slightly perturbed start, collapses; the run stops with a
    clear error. With k_theta > 0 the same load is carried."""
    ring = Ring()
    free = build_ideal(ring, "empty", Stiffness.default(k_theta_nmm_per_rad=0.0))
    x = free.initial_state()
    load = kernel_load(free, Load(pressure_mpa=1e-4))
    ev = np.linalg.eigvalsh(free.stiffness_matrix(x, load))
    assert ev[0] < 0.0
    # the floppy subspace: the cavity's area Hessian on it has negative directions
    h0 = free.stiffness_matrix(x)
    w, q = np.linalg.eigh(h0)
    floppy = q[:, np.abs(w) < 1e-8 * w.max()]
    area_h = _cavity_area_hessian(free, x)
    assert np.linalg.eigvalsh(floppy.T @ area_h @ floppy)[0] < 0.0
    rng = np.random.default_rng(0)
    x0 = x + rng.normal(scale=1e-3, size=x.shape)
    with pytest.raises(RingCollapseError, match="bulk step 0"):
        quasi_static(free, [Load(pressure_mpa=1e-3)], x0)
    hinged = build_ideal(ring, "empty", Stiffness.default(k_theta_nmm_per_rad=200.0))
    small = kernel_load(hinged, Load(pressure_mpa=1e-4))
    ev = np.linalg.eigvalsh(hinged.stiffness_matrix(x, small))
    assert ev[3] > 0.0 and abs(ev[0]) < 1e-8 * ev[-1]
    ramp = quasi_static(hinged, [Load(pressure_mpa=1e-3)], x0)
    assert ramp.steps[0].cavity_area_mm2 < ring.cavity_area


def _cavity_area_hessian(model, x, h=1e-4):
    n = model.ring.n_cells
    size = x.size

    def grad(flat):
        p = flat.reshape(-1, 2)[:n]
        g = np.zeros_like(flat).reshape(-1, 2)
        nxt, prv = np.roll(p, -1, axis=0), np.roll(p, 1, axis=0)
        g[:n, 0] = 0.5 * (nxt[:, 1] - prv[:, 1])
        g[:n, 1] = 0.5 * (prv[:, 0] - nxt[:, 0])
        return g.reshape(-1)

    flat = x.reshape(-1)
    hess = np.zeros((size, size))
    for i in range(size):
        e = np.zeros(size)
        e[i] = h
        hess[:, i] = (grad(flat + e) - grad(flat - e)) / (2 * h)
    return 0.5 * (hess + hess.T)


def hand_bulk_modulus(ring: Ring, ea: float, pressure: float) -> float:
    """B of the empty ring with one outer segment per cell, by hand.

    By symmetry the inner nodes move radially by dr and the outer ones by dR (the
    cell is mirror-symmetric, so it does not turn, and the corner angles do not
    change: k_theta does not enter). Per cell: inner chord 2 r s, outer 2 R s
    (s = sin(pi/n)), radial R - r, stiffnesses EA/L; the pressure's energy is
    P h (R^2/2) sin(2 pi/n). Equilibrium:
        4 s^2 k_i dr - k_r (dR - dr) = 0,
        4 s^2 k_o dR + k_r (dR - dr) = -P h R sin(2 pi/n),
    and the area strain of the cavity is -2 dr / r.
    """
    n, r, big_r, h = ring.n_cells, ring.inner_radius, ring.outer_radius, ring.height
    s = math.sin(math.pi / n)
    k_i, k_o, k_r = ea / (2 * r * s), ea / (2 * big_r * s), ea / (big_r - r)
    c = k_r / (4 * s * s * k_i + k_r)
    d_big = -pressure * h * big_r * math.sin(2 * math.pi / n) / (4 * s * s * k_o + k_r - k_r * c)
    return pressure / (-2 * c * d_big / r)


def test_bulk_modulus_of_a_small_ring_matches_the_hand_calculation():
    ring = Ring(n_cells=6, outer_segments=1)
    st = Stiffness.default(k_theta_nmm_per_rad=200.0)
    model = build_ideal(ring, "empty", st)
    p = 1e-4
    rng = np.random.default_rng(0)
    x0 = model.initial_state() + rng.normal(scale=1e-3, size=(model.n_nodes, 2))
    ramp = quasi_static(model, [Load(), Load(pressure_mpa=p)], x0, force_tolerance_n=1e-9)
    a0, a1 = ramp.column("cavity_area_mm2")
    b = p / ((a0 - a1) / a0)
    assert b == pytest.approx(hand_bulk_modulus(ring, st.wall_axial_rigidity_n, p), rel=1e-4)


def test_cord_and_pressure_agree_where_the_cord_touches_everywhere():
    """P = T f / (R h) with f = 1.

    On the regular 48-gon the cord pushes every outer node with 2 T sin(pi/48), the
    pressure with P h R sin(2 pi/48): the same forces for T = P R h up to the factor
    cos(pi/48) = 0.998. The responses then agree to that factor where the load's own
    geometric stiffness (a string's T/L, the follower pressure's P h) is negligible
    against the ring's; docs/ring.md shows where it is not (near buckling).
    """
    ring = Ring()
    model = build_ideal(ring, "empty", Stiffness.default(k_theta_nmm_per_rad=2e4))
    x0 = model.initial_state()
    p = 1e-3
    t = p * ring.outer_radius * ring.height
    m = ring.n_cells * ring.outer_segments
    f0 = model.energy_and_forces(x0)[2]
    f_p = model.energy_and_forces(x0, kernel_load(model, Load(pressure_mpa=p)))[2] - f0
    f_t = model.energy_and_forces(x0, kernel_load(model, Load(cord_tension_n=t)))[2] - f0
    assert np.allclose(f_t * math.cos(math.pi / m), f_p, rtol=1e-9, atol=1e-12)
    by_p = quasi_static(model, [Load(), Load(pressure_mpa=p)], x0, force_tolerance_n=1e-9)
    by_t = quasi_static(model, [Load(), Load(cord_tension_n=t)], x0, force_tolerance_n=1e-9)
    step = by_t.steps[1]
    assert step.cord_fraction == pytest.approx(1.0)
    assert step.pressure_equivalent_mpa == pytest.approx(p)
    a0 = by_p.steps[0].cavity_area_mm2
    strain_p = (a0 - by_p.steps[1].cavity_area_mm2) / a0
    strain_t = (a0 - step.cavity_area_mm2) / a0
    assert strain_t / strain_p == pytest.approx(1 / math.cos(math.pi / m), rel=1e-3)


def test_work_of_the_load_equals_the_stored_energy_between_converged_steps():
    model = build_ideal(Ring(), "disk:45")
    loads = bulk_loads(0.015, 20, unload=False, start=0.01)
    ramp = quasi_static(model, loads, force_tolerance_n=1e-8)
    for s in ramp.steps[1:]:
        assert not s.rearranged
        assert abs(s.dissipated_nmm) < 2e-4 * abs(s.load_work_nmm)


def test_a_snap_dissipates_energy_and_is_reported():
    """The 45 mm single-disk ring buckles between 0.03 and 0.04 MPa."""
    model = build_ideal(Ring(), "disk:45")
    ramp = quasi_static(model, bulk_loads(0.04, 8, unload=False))
    snaps = [s for s in ramp.steps if s.rearranged and s.step > 1]
    assert snaps
    assert max(s.dissipated_nmm for s in snaps) > 10.0


def test_shear_loading_and_unloading_keeps_the_fixed_segment():
    model = build_ideal(Ring(), "disk:45")
    pre = quasi_static(model, [Load(pressure_mpa=0.01)])
    x = pre.states[-1]
    setup = ShearSetup.at(model, x, control="force")
    ramp = quasi_static(model, shear_loads(0.01, 6.0, 3), x, shear=setup, kind="shear")
    states = ramp.states
    assert np.array_equal(states[:, list(setup.fixed_nodes)],
                          np.repeat(x[None, list(setup.fixed_nodes)], len(states), axis=0))
    u = ramp.column("shear_displacement_mm")
    assert u[3] > u[1] > 0.0


def test_shear_modulus_of_one_cell_is_linear_in_pressure_at_a_fixed_network():
    """VanderWerf et al. 2020 / Zhang et al. 2023: at a fixed network G is linear in P.

    The 7-disk packing in ``data/n7_packing.json`` (a jammed packing of the default
    cell); the slope dG/dP is reported in docs/ring.md.
    """
    from pathlib import Path

    from multiscale.dem.packing import read_packings
    from multiscale.ring._cell import fixed_network_shear

    packing = read_packings(Path(__file__).parents[1] / "dem" / "data" / "n7_packing.json")[0]
    shear = fixed_network_shear(Ring().cell, packing, np.linspace(1e-4, 1e-3, 5))
    assert shear.same_network
    assert np.all(np.diff(shear.pressures) > 0)
    # linear: the line fits to 1e-5 of G while G itself changes by more than 10 times that
    assert shear.max_residual < 1e-5
    change = abs(shear.slope) * np.ptp(shear.pressures) / abs(shear.intercept)
    assert change > 10 * shear.max_residual
    assert shear.slope < 0.0  # this packing: G falls with P, as in periodic packings


def test_the_stability_check_ignores_fixed_nodes_and_finite_difference_noise():
    """A stable state with the shear's two fixed nodes: the full finite-difference Hessian
    has large negative eigenvalues (the fixed rows carry no force, the symmetrised matrix is
    meaningless there), the check on the free coordinates finds none; a stable pressurised
    ring is not pushed."""
    from multiscale.ring.checks import unstable_mode

    ring = Ring(n_cells=8, outer_segments=2)
    model = build_ideal(ring, "empty", Stiffness.default(k_theta_nmm_per_rad=10.0))
    x = model.initial_state()
    setup = ShearSetup.at(model, x, control="force")
    kl = kernel_load(model, Load(), setup)
    assert np.linalg.eigvalsh(model.stiffness_matrix(x, kl))[0] < -10.0
    assert unstable_mode(model, x, kl) is None
    hinged = build_ideal(ring, "empty", Stiffness.default(k_theta_nmm_per_rad=100.0))
    ramp = quasi_static(hinged, [Load(pressure_mpa=1e-3)], stability=True)
    assert ramp.steps[0].instabilities == 0
