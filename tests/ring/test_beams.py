"""Physics of the ring's walls as beams: bending, hinges, wall contact, as-built state, grips.

Closed forms (the pinned beam), convergence in the segment length, invariants (forces are
minus the gradient, Newton's third law, a stress-free rest state, the reaction of the
grip balanced by the clamp) and the monotonicity of the compliance in the hinges'
stiffness. The closed-form stiffnesses (:meth:`Stiffness.default`) unless a test is
about the FEM link.
"""

import numpy as np
import pytest

from multiscale.errors import RingCollapseError
from multiscale.geometry import Ring
from multiscale.measure.affine import signed_shear_strain
from multiscale.ring import RingModel, Stiffness, bulk_loads, kernel_load, quasi_static
from multiscale.ring import _kernels as kern
from multiscale.ring._wall_contact import closest_node_segment
from multiscale.ring.loads import KernelLoad, Load
from multiscale.ring.ramp import MAX_SHEAR_DISPLACEMENT_MM, shear_by_displacement
from multiscale.ring.relax import FORCE_TOLERANCE_N
from multiscale.ring.structure import AsBuilt

RING = Ring()
#: Cord tension of an equivalent pressure of 0.05 MPa on the outer wall, N.
CORD_N = 0.05 * RING.outer_radius * RING.height


def _secant_bulk_modulus(ramp) -> float:
    """``-dP / (dA/A0)`` of the cavity from the first to the last step, MPa."""
    area = ramp.column("cavity_area_mm2")
    p = ramp.column("pressure_equivalent_mpa")
    return float(-(p[-1] - p[0]) / ((area[-1] - area[0]) / area[0]))


def _cord_ramp(model, steps=1):
    return quasi_static(model, bulk_loads(CORD_N, steps, unload=False, kind="cord"))


# ------------------------------------------------------------- 1. pinned beam
def _pinned_beam(n, length_mm, ei_nmm2, ea_n, force_n):
    """A straight chain of ``n`` segments on the x axis, ends fixed (free to rotate: no
    hinge spring), angle springs ``EI / l`` at the interior nodes, a dead force
    ``-force_n`` (y) on the mid node: the kernel's arrays and the straight state."""
    x = np.zeros((n + 1, 2))
    x[:, 0] = np.linspace(0.0, length_mm, n + 1)
    ell = length_mm / n
    bonds = np.stack([np.arange(n), np.arange(1, n + 1)], axis=1).astype(np.int64)
    joints = np.array([(i, i - 1, i + 1) for i in range(1, n)], dtype=np.int64)
    free = np.ones(n + 1)
    free[[0, n]] = 0.0
    none2, none = np.zeros((0, 2), dtype=np.int64), np.zeros(0, dtype=np.int64)
    system = kern.RingSystem(
        n + 1, bonds, np.full(n, ell), np.full(n, ea_n / ell), joints,
        np.full(n - 1, np.pi), np.full(n - 1, ei_nmm2 / ell), 0, np.zeros(0), 1.0,
        none2, np.zeros(0), 2.0, none2, none, np.zeros(0), 2.0, none2, 0.0, 2.0, x.copy(), np.inf,
        none, 0.0, 0.0, np.array([n // 2], dtype=np.int64), np.array([[0.0, -force_n]]),
        x[[n // 2]].copy(), none, np.zeros((0, 2)), free, np.zeros(kern.PARTS_BUFFER))
    return x, system


def _forces(x, system):
    f = np.zeros_like(x)
    kern.ring_energy_forces(x, f, *system)
    return f


def _newton(x, system, dofs, step_mm=1e-6, iterations=4):
    """Newton's method on ``dofs`` with the Hessian by central differences of the forces."""
    x = x.copy()
    for _ in range(iterations):
        flat = x.reshape(-1)
        k = np.empty((len(dofs), len(dofs)))
        for col, i in enumerate(dofs):
            xp, xm = flat.copy(), flat.copy()
            xp[i] += step_mm
            xm[i] -= step_mm
            k[:, col] = -(_forces(xp.reshape(-1, 2), system).reshape(-1)[dofs]
                          - _forces(xm.reshape(-1, 2), system).reshape(-1)[dofs]) / (2 * step_mm)
        flat[dofs] += np.linalg.solve(0.5 * (k + k.T), _forces(x, system).reshape(-1)[dofs])
    return x


def test_pinned_beam_converges_to_euler_bernoulli_as_one_over_n_squared():
    """delta = P L^3 / (48 EI) for a point force at mid-span; the angle springs EI/l make
    the central difference of the curvature, whose error at the force's kink is
    +2/n^2 exactly (12.5 %, 3.1 %, 0.8 % at n = 4, 8, 16)."""
    length, t, h, e = 100.0, 2.0, 10.0, 3500.0
    ei, ea = e * h * t**3 / 12.0, e * t * h
    force = 1e-3  # N: deflection 1e-3 mm, geometric and axial effects ~1e-7 of it
    exact = force * length**3 / (48.0 * ei)
    errors = {}
    for n in (4, 8, 12, 16):
        x, system = _pinned_beam(n, length, ei, ea, force)
        x = _newton(x, system, np.arange(2, 2 * n))
        assert np.abs(_forces(x, system)).max() < 1e-6 * force  # round-off: EA/l x 1e-16
        errors[n] = -x[n // 2, 1] / exact - 1.0
    for n, err in errors.items():  # the discrete beam's error, to the FD Hessian's 1e-4
        assert err * n**2 == pytest.approx(2.0, rel=1e-3)
    assert errors[4] / errors[8] == pytest.approx(4.0, rel=1e-3)
    assert errors[8] / errors[16] == pytest.approx(4.0, rel=1e-3)
    # n = 10 is 2/n^2 = 2.0 % exactly: the first even n below 2 % is 12
    assert 0.0 < errors[12] < errors[8] and errors[12] < 0.02


# ------------------------------------------------- 2. convergence in segments
def test_halving_the_segments_changes_the_empty_rings_bulk_modulus_by_under_2_percent():
    """Empty ring under the cord, secant B of the cavity: 10 mm segments give 686.7 MPa,
    5 mm 697.4 (+1.6 %), 2.5 mm 704.1 (+1.0 %): converging, though slower than the pinned
    beam's 1/n^2 (the imperfect ring's response is not a single smooth bending mode)."""
    b = {}
    for seg in (10.0, 5.0):
        model = RingModel.build(RING, "empty", Stiffness.default(),
                                as_built=AsBuilt(segment_length_mm=seg))
        b[seg] = _secant_bulk_modulus(_cord_ramp(model, 3))
    assert b[10.0] > 0
    assert abs(b[5.0] / b[10.0] - 1.0) < 0.02


@pytest.mark.slow
def test_halving_the_segments_changes_the_one_disk_rings_bulk_modulus_by_under_2_percent():
    """45 mm disk in every cell: 324.0 MPa (10 mm) and 330.3 MPa (5 mm), +1.96 %."""
    b = {}
    for seg in (10.0, 5.0):
        model = RingModel.build(RING, "disk:45", Stiffness.default(),
                                as_built=AsBuilt(segment_length_mm=seg))
        b[seg] = _secant_bulk_modulus(_cord_ramp(model, 3))
    assert abs(b[5.0] / b[10.0] - 1.0) < 0.02


# --------------------------------------------------------- 3. wall contact
def _min_wall_distance(model, x) -> float:
    """Closest centre-lines of walls not joined to each other (node to segment), mm."""
    offsets, neighbours = model.structure.node_neighbours
    return float(closest_node_segment(np.ascontiguousarray(x[: model.n_nodes]),
                                      model._arrays["bonds"], offsets, neighbours)[2])


def _collapse(model, pressure_mpa=0.002):
    """Free hinges under pressure: the ring folds flat (cavity ~33000 -> ~2500 mm2)."""
    return model.relax(model.initial_state(), kernel_load(model, Load(pressure_mpa=pressure_mpa)),
                       max_steps=400_000)


@pytest.fixture(scope="module")
def collapsed():
    model = RingModel.build(RING, "empty", Stiffness.default(k_theta_nmm_per_rad=0.0))
    return model, _collapse(model)


def test_walls_pressed_together_touch_and_do_not_pass_through(collapsed):
    model, res = collapsed
    x0 = model.initial_state()
    assert model.cavity_area(res.x) < 0.2 * model.cavity_area(x0)  # it did fold
    assert model.touching_walls(res.x) > 10
    assert res.parts[kern.WALL] > 0
    assert _min_wall_distance(model, res.x) > 0.5 * RING.wall_thickness
    # without the contact the same load makes walls cross: the contact is what holds
    loose = RingModel.build(RING, "empty", Stiffness.default(k_theta_nmm_per_rad=0.0),
                            as_built=AsBuilt(wall_contact=False))
    with pytest.raises(RingCollapseError):
        _collapse(loose)


def test_a_disk_squeezed_between_walls_stays_in_its_cell():
    model = RingModel.build(RING, "disk:45", Stiffness.default(k_theta_nmm_per_rad=0.0))
    x = _collapse(model, 0.5).x  # the disks hold the cells open; walls touch at 0.5 MPa
    assert model.touching_walls(x) > 0
    c = model.contacts(x, threshold_n=1.0)
    assert len(c["pw"]) > 0  # disks are pressed by walls
    a = model._arrays
    # every disk centre inside its cell's centre-line polygon (any overlap allowed)
    assert kern.escaped_disks(x, model.n_nodes, a["loops"], model.disk_cells, a["radii"],
                              0.5 * RING.wall_thickness, np.inf)[0] == -1
    assert _min_wall_distance(model, x) > 0.5 * RING.wall_thickness


# -------------------------------------------------------------- 4. as built
def _empty(as_built, **stiffness):
    return RingModel.build(RING, "empty", Stiffness.default(**stiffness), as_built=as_built)


def test_the_as_built_state_is_stress_free_and_follows_the_moved_nodes():
    model = _empty(AsBuilt(imperfection_mm=0.3, seed=3))
    x0 = model.initial_state()
    st = model.structure
    moved = x0[: RING.n_nodes] - np.asarray(RING.nodes)
    assert np.sqrt(np.mean(np.sum(moved**2, axis=1))) == pytest.approx(0.3, rel=0.3)
    d = x0[st.bonds[:, 1]] - x0[st.bonds[:, 0]]
    np.testing.assert_allclose(np.hypot(*d.T), st.rest_lengths_mm, rtol=0, atol=1e-12)
    u, parts, f = model.energy_and_forces(x0)
    assert abs(u) < 1e-20 and np.abs(f).max() < 1e-9


def test_the_imperfection_changes_the_ramp_and_its_seed_reproduces_it():
    ramps = {}
    for key in ((0.0, 0), (0.3, 0), (0.3, 0, "again"), (0.3, 1)):
        ramps[key] = _cord_ramp(_empty(AsBuilt(imperfection_mm=key[0], seed=key[1])), 2)
    area = {k: r.column("cavity_area_mm2") for k, r in ramps.items()}
    # beyond the solver's tolerance: a force of 1e-6 N moves a node by ~1e-6 mm
    assert np.abs(area[(0.0, 0)][-1] - area[(0.3, 0)][-1]) > 1e-2
    assert np.abs(area[(0.3, 0)][-1] - area[(0.3, 1)][-1]) > 1e-2
    np.testing.assert_array_equal(ramps[(0.3, 0)].states, ramps[(0.3, 0, "again")].states)
    assert not np.array_equal(ramps[(0.3, 0)].states, ramps[(0.3, 1)].states)


# ---------------------------------------------------------------- 5. hinges
K_THETAS = (0.0, 173.5, 347.0)  # free, the FEM's printed neck, twice it


@pytest.fixture(scope="module")
def hinge_ramps():
    """Empty ring, cord ramp in one step, for each k_theta: (perfect ring, imperfect)."""
    return {(k, imp): _cord_ramp(_empty(AsBuilt(imperfection_mm=imp),
                                        k_theta_nmm_per_rad=k), 1)
            for k in K_THETAS for imp in (0.0, 0.3)}


def test_stiffer_hinges_never_let_the_cord_shorten_more(hinge_ramps):
    """The cord's work conjugate is its length: the compliance T dL is monotone in any
    spring added to a stress-free state (K^-1 falls in the Loewner order)."""
    for imp in (0.0, 0.3):
        shortening = [-np.diff(hinge_ramps[(k, imp)].column("cord_length_mm"))[0]
                      for k in K_THETAS]
        assert shortening[0] > 0
        assert shortening[0] >= shortening[1] >= shortening[2]


def test_free_hinges_shield_the_cavity_so_its_b_falls_with_stiffer_hinges(hinge_ramps):
    """Not monotone the other way: with free hinges the cells shear (the outer wall turns
    about the inner one) and the radial walls, pinned at both ends, carry no force: the
    cord shortens the outer wall and the cavity does not change (perfect ring, dA < 1e-3
    mm2 of 33000). Hinges transmit the load to the cavity: B of the cavity falls from
    ~3e4 MPa (k = 0, imperfect) to 787 (173.5) and 473 MPa (347)."""
    da0 = np.diff(hinge_ramps[(0.0, 0.0)].column("cavity_area_mm2"))[0]
    assert abs(da0) < 1e-3
    b = [_secant_bulk_modulus(hinge_ramps[(k, 0.3)]) for k in K_THETAS]
    assert b[0] > b[1] > b[2] > 0


@pytest.mark.slow
def test_stiffer_hinges_never_let_the_cord_shorten_more_with_disks():
    shortening = []
    for k in K_THETAS:
        model = RingModel.build(RING, "disk:45", Stiffness.default(k_theta_nmm_per_rad=k))
        shortening.append(-np.diff(_cord_ramp(model, 1).column("cord_length_mm"))[0])
    assert shortening[0] >= shortening[1] >= shortening[2] > 0


# ----------------------------------------------------------------- 6. shear
@pytest.fixture(scope="module")
def sheared():
    """~15 s: the reaction stays below 0.4 N (the ring turns about the clamp on its
    hinges), so the controller doubles u until the largest travel, 10 mm."""
    model = RingModel.build(RING, "disk:45", Stiffness.default())
    load = Load(cord_tension_n=20.0)
    x0 = model.relax(model.initial_state(), kernel_load(model, load)).x
    ramp = shear_by_displacement(model, x0, load, max_force_n=4.0, steps=4, unload=False)
    return model, x0, ramp


@pytest.mark.slow
def test_the_grips_reaction_is_balanced_by_the_clamp(sheared):
    """reaction + clamp = the residual forces of all other free points along d
    (Newton's third law), each below the tolerance: the imbalance is bounded by their
    number times it (measured up to 2.4e-5 N, 240 points; the grip's and clamp's own
    6 nodes x 1e-6 N would not bound it)."""
    model, _, ramp = sheared
    setup = ramp.shear
    d = np.array(setup.direction)
    reaction, clamp = ramp.column("shear_force_n"), ramp.column("clamp_force_n")
    held = list(setup.loaded_nodes) + list(setup.fixed_nodes)
    for k, x in enumerate(ramp.states):
        load = kernel_load(model, Load(cord_tension_n=ramp.steps[k].cord_tension_n))
        f = model.energy_and_forces(x, load)[2]
        others = np.delete(f, held, axis=0) @ d
        assert reaction[k] + clamp[k] == pytest.approx(others.sum(), abs=1e-9)
    n_free = model.n_nodes + model.n_disks - len(setup.fixed_nodes)
    np.testing.assert_allclose(reaction, -clamp, rtol=0, atol=n_free * FORCE_TOLERANCE_N)
    assert reaction[-1] > 0.1


@pytest.mark.slow
@pytest.mark.slow
def test_the_shear_stops_at_the_largest_displacement(sheared):
    _, _, ramp = sheared
    u = ramp.column("shear_displacement_imposed_mm")
    assert u.max() == pytest.approx(MAX_SHEAR_DISPLACEMENT_MM, rel=1e-12)
    assert ramp.ended == "displacement"


@pytest.mark.slow
def test_a_positive_displacement_gives_a_positive_reaction_and_strain(sheared):
    model, x0, ramp = sheared
    setup = ramp.shear
    u = ramp.column("shear_displacement_imposed_mm")
    reaction = ramp.column("shear_force_n")
    assert u[0] == 0 and np.all(np.diff(u) > 0)
    assert np.all(reaction[1:] > 0) and np.all(np.diff(reaction) > 0)
    strain, _ = signed_shear_strain(ramp.states[:, model.cavity_nodes],
                                    direction=setup.strain_direction())
    assert np.all(strain[1:] > 0)
    # the clamp holds, the grip imposes its displacement exactly
    fixed = list(setup.fixed_nodes)
    for x in ramp.states:
        np.testing.assert_array_equal(x[fixed], x0[fixed])
    d, ref = np.array(setup.direction), np.array(setup.reference)
    along = (ramp.states[:, list(setup.loaded_nodes)] - ref) @ d
    # round-off of coordinates ~150 mm over a dozen steps: measured 2e-12 mm
    np.testing.assert_allclose(along, np.broadcast_to(u[:, None], along.shape), rtol=0,
                               atol=1e-10)


# ------------------------------------------------- 7. gradient, third law
def test_forces_are_minus_the_gradient_with_walls_and_disks_touching():
    model = RingModel.build(RING, "disk:45", Stiffness.default(k_theta_nmm_per_rad=0.0))
    x = _collapse(model, 0.5).x  # 8 wall pairs and 133 disk-wall contacts touch
    assert model.touching_walls(x) > 0 and len(model.contacts(x)["pw"]) > 0
    contacts = model.wall_contacts(x)
    load = kernel_load(model, Load(pressure_mpa=0.01, cord_tension_n=5.0))
    u0, parts, f = model.energy_and_forces(x, load, contacts)
    assert parts[kern.WALL] > 0 and parts[kern.CONTACT] > 0
    h = 1e-6
    rng = np.random.default_rng(0)
    flat = x.reshape(-1)
    for i in rng.choice(flat.size, 200, replace=False):
        xp, xm = flat.copy(), flat.copy()
        xp[i] += h
        xm[i] -= h
        up = model.energy_and_forces(xp.reshape(-1, 2), load, contacts)[0]
        um = model.energy_and_forces(xm.reshape(-1, 2), load, contacts)[0]
        # central differences of an energy ~u0: round-off u0 eps / h, curvature O(h^2)
        assert -(up - um) / (2 * h) == pytest.approx(f.reshape(-1)[i],
                                                     abs=1e-4 + abs(u0) * 1e-8)
    # Newton's third law: no load, no support: the internal forces sum to zero, no torque
    f = model.energy_and_forces(x, KernelLoad(), contacts)[2]
    scale = np.abs(f).max()
    assert scale > 1.0
    np.testing.assert_allclose(f.sum(axis=0), 0.0, atol=1e-9 * scale * len(f))
    torque = np.sum(x[:, 0] * f[:, 1] - x[:, 1] * f[:, 0])
    assert abs(torque) < 1e-9 * scale * len(f) * np.abs(x).max()


# ----------------------------------------------------------- 8. FEM link
@pytest.mark.slow
def test_the_default_stiffness_is_the_fem_calibration_and_b_follows_it():
    from multiscale.ring.calibrated import StiffnessChoice

    def b_of(ring, choice=None):
        model = RingModel.build(ring, "disk:45", choice)
        ramp = quasi_static(model, bulk_loads(0.02, 1, unload=False, kind="pressure"))
        return model, _secant_bulk_modulus(ramp), ramp

    model, b, ramp = b_of(RING)
    assert model.stiffness.source.startswith("fem")
    assert model.stiffness.alpha != 2.0 and model.stiffness.disk_wall_alpha != 2.0
    assert ramp.steps[-1].n_pw > 0  # the disks carry load: E_p can matter
    soft, b_soft, _ = b_of(RING, StiffnessChoice(particle_youngs_modulus_mpa=1750))
    assert soft.stiffness.k_pp_n_per_mm < model.stiffness.k_pp_n_per_mm
    thick, b_thick, _ = b_of(Ring(hinge_thickness=0.8))
    assert thick.stiffness.k_theta_nmm_per_rad > model.stiffness.k_theta_nmm_per_rad
    assert abs(b_soft / b - 1) > 1e-3
    assert abs(b_thick / b - 1) > 1e-3
