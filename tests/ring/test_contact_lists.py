"""The ring's exact shortcuts: the disk-wall Verlet list, the compiled Hessian and the
stability check's Cholesky test, and the frictional shear's plateau ending."""

import numpy as np
import pytest

from multiscale.errors import ParameterError
from multiscale.geometry import Ring
from multiscale.ring import Friction, Load, RingModel, Stiffness, kernel_load
from multiscale.ring import _kernels as kern
from multiscale.ring.checks import stiffness_matrix, unstable_mode
from multiscale.ring.model import WALL_SKIN_MM
from multiscale.ring.ramp import PLATEAU_FRACTION, shear_by_displacement

from .conftest import build_ideal

N7 = "studies/packings/N7/packings.json:0"


def _pressed(model, seed=0):
    """The model's start with its disks pushed out onto the walls (dozens of disk-wall
    contacts), and a friction history there."""
    x = model.initial_state()
    x[model.n_nodes: model.n_nodes + model.n_disks] *= 1.004
    return x, model.friction_history(x)


def _forces(model, x, load, contacts, history, live=None):
    system = model.system(load, contacts, history)
    if live is not None:
        system = system._replace(pw_live=live)
    f = np.zeros_like(x)
    energy = kern.ring_energy_forces(x, f, *system)
    return energy, f, system.parts


def test_the_disk_wall_list_leaves_out_only_pairs_that_cannot_touch():
    """Listed at x0, the list gives the forces of all candidate pairs bit for bit at any
    state whose rows moved less than half the skin; it holds a fraction of the pairs; a
    disk moved further makes the lists stale (the relaxation lists them again)."""
    model = RingModel.build(Ring(), N7, friction=Friction())
    x0, history = _pressed(model)
    contacts = model.wall_contacts(x0)
    _, pw = model.candidate_pairs
    everything = np.arange(len(pw), dtype=np.int64)
    assert 0 < len(contacts.disk_walls) < 0.2 * len(pw)
    load = kernel_load(model, Load(cord_tension_n=20.0))
    rng = np.random.default_rng(1)
    n = model.n_nodes + model.n_disks
    for _ in range(3):
        x = x0.copy()
        step = rng.normal(size=(n, 2))
        step *= 0.49 * WALL_SKIN_MM / np.linalg.norm(step, axis=1).max()
        x[:n] += step
        e_list, f_list, parts = _forces(model, x, load, contacts, history)
        e_all, f_all, _ = _forces(model, x, load, contacts, history, everything)
        assert not parts[kern.REBUILD]
        assert parts[kern.CONTACT] > 0.0 and parts[kern.FRICTION] > 0.0
        assert e_list == e_all
        np.testing.assert_array_equal(f_list, f_all)
    x = x0.copy()
    x[model.n_nodes] += [0.51 * WALL_SKIN_MM, 0.0]
    with pytest.raises(ParameterError, match="stale"):
        model.energy_and_forces(x, load, contacts, history)


def test_the_compiled_hessian_is_the_central_differences_of_the_forces():
    """Column by column, bit for bit, the Python central differences of the forces."""
    model = RingModel.build(Ring(), N7, friction=Friction())
    x, history = _pressed(model)
    load = kernel_load(model, Load(cord_tension_n=20.0))
    contacts = model.wall_contacts(x)
    dofs = np.random.default_rng(2).choice(x.size, 40, replace=False)
    h = stiffness_matrix(model, x, load, 1e-6, dofs, contacts, history)
    flat = x.reshape(-1)
    columns = np.empty((len(dofs), len(dofs)))
    for col, i in enumerate(dofs):
        xp, xm = flat.copy(), flat.copy()
        xp[i] += 1e-6
        xm[i] -= 1e-6
        fp = model.energy_and_forces(xp, load, contacts, history)[2].reshape(-1)[dofs]
        fm = model.energy_and_forces(xm, load, contacts, history)[2].reshape(-1)[dofs]
        columns[:, col] = -(fp - fm) / 2e-6
    np.testing.assert_array_equal(h, 0.5 * (columns + columns.T))
    assert np.abs(h).max() > 1.0


@pytest.mark.parametrize("k_theta", [0.0, 200.0])
def test_the_cholesky_test_agrees_with_the_lowest_eigenvalue(k_theta):
    """The free-hinge ring under pressure has a negative curvature (the stability check
    finds it, and the energy along it curves down); with hinges there is none."""
    model = build_ideal(Ring(), "empty", Stiffness.default(k_theta_nmm_per_rad=k_theta))
    x = model.initial_state()
    kl = kernel_load(model, Load(pressure_mpa=0.05))
    lowest = np.linalg.eigvalsh(model.stiffness_matrix(x, kl, step_mm=1e-9))[0]
    mode = unstable_mode(model, x, kl)
    if k_theta == 0.0:
        assert lowest < -1e-2 and mode is not None
        e = [model.energy_and_forces(x + s * mode, kl)[0] for s in (-1e-2, 0.0, 1e-2)]
        assert e[0] + e[2] - 2 * e[1] < 0.0
    else:
        assert lowest > -1e-2 and mode is None


def test_a_frictional_shear_ends_where_its_reaction_stops_rising():
    """The 7-particle ring on its sheet: the loading ends on the plateau (the last step's
    stiffness below PLATEAU_FRACTION of the first's), not at the largest travel; the
    frictionless ring (the goldens' model) never ends that way by default."""
    ring = Ring()
    model = RingModel.build(ring, N7, friction=Friction())
    load = Load(cord_tension_n=0.03 * ring.outer_radius * ring.height)
    start = model.relax(model.initial_state(), kernel_load(model, load))
    ramp = shear_by_displacement(model, start.x, load, 12.0, 12, unload=False,
                                 max_displacement_mm=10.0, history=start.history)
    assert ramp.ended == "plateau"
    u = ramp.column("shear_displacement_mm")
    f = ramp.column("shear_force_n")
    assert u[-1] < 10.0 and f[-1] < 12.0
    first = f[1] / u[1]
    assert f[-1] - f[-2] < PLATEAU_FRACTION * first * (u[-1] - u[-2])
    assert np.all(np.diff(f)[:-1] >= PLATEAU_FRACTION * first * np.diff(u)[:-1])


def test_the_frictional_time_scale_is_the_measured_curvature_with_its_margin():
    """Frictionless models keep the Gershgorin bound (bit for bit part 1); with friction
    the power iteration finds the largest eigenvalue of the Hessian (within 5 %) and FIRE
    uses CURVATURE_MARGIN times it, far below the bound."""
    from multiscale.ring.relax import CURVATURE_MARGIN, curvature_rate

    plain = RingModel.build(Ring(), N7)
    x = plain.initial_state()
    load = kernel_load(plain, Load(cord_tension_n=20.0))
    assert curvature_rate(plain, plain.system(load, plain.wall_contacts(x)), x) == (
        plain.stiffest_rate())
    model = RingModel.build(Ring(), N7, friction=Friction())
    x, history = _pressed(model)
    system = model.system(load, model.wall_contacts(x), history)
    lam = np.linalg.eigvalsh(model.stiffness_matrix(x, load, 1e-7, history=history))
    rate = curvature_rate(model, system, x)
    assert rate / CURVATURE_MARGIN == pytest.approx(np.abs(lam).max(), rel=0.05)
    assert rate < 0.5 * model.stiffest_rate()


def test_a_shear_step_that_does_not_converge_ends_the_loading_there():
    """A step FIRE cannot bring to the tolerance (here: a step limit of 3000) ends the
    loading branch at the last converged state, recorded, instead of failing the ramp."""
    ring = Ring()
    model = RingModel.build(ring, N7, friction=Friction())
    load = Load(cord_tension_n=0.01 * ring.outer_radius * ring.height)
    start = model.relax(model.initial_state(), kernel_load(model, load))
    ramp = shear_by_displacement(model, start.x, load, 12.0, 12, unload=False,
                                 history=start.history, max_steps=3000)
    assert ramp.ended.startswith("not converged: ") and "3000 steps" in ramp.ended
    assert len(ramp.steps) == 1 and ramp.steps[0].shear_displacement_imposed_mm == 0.0


def test_the_cords_hull_sorted_from_the_last_order_is_the_hull_sorted_afresh():
    """The insertion sort from the previous evaluation's order gives the same hull as a
    sort from scratch, whatever the order it starts from, and leaves the order sorted."""
    rng = np.random.default_rng(5)
    angles = np.sort(rng.uniform(0.0, 2 * np.pi, 96))
    points = np.c_[np.cos(angles), np.sin(angles)] * rng.uniform(0.9, 1.0, (96, 1))
    order = np.arange(96, dtype=np.int64)
    for _ in range(20):
        points += rng.normal(0.0, 0.01, points.shape)
        fresh = kern.convex_hull(points)
        assert np.array_equal(kern.convex_hull(points, order), fresh)
        key = points[:, 0] + 1e-12 * points[:, 1]
        assert np.all(np.diff(key[order]) >= 0.0)
        assert sorted(order) == list(range(96))
    # the hull's every vertex turns left, every point lies inside
    def cross(u, v):
        return u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]

    hull = points[fresh]
    edges = np.roll(hull, -1, axis=0) - hull
    assert np.all(cross(edges, np.roll(edges, -1, axis=0)) > 0.0)
    for a, e in zip(hull, edges, strict=True):
        assert np.all(cross(e, points - a) >= -1e-12)


def test_the_frictional_contacts_start_is_that_of_the_histories_state():
    """The springs' stiffness and limit (``contact_start``) are those of the step's start:
    recomputed with the history, the forces do not change with ``x`` passing through it."""
    model = RingModel.build(fill=N7, stiffness=Stiffness.default(), friction=Friction())
    x, history = _pressed(model)
    system = model.system(kernel_load(model, Load(cord_tension_n=20.0)),
                          model.wall_contacts(x), history)
    touching = system.start_pw[:, 0] > 0.0
    assert touching.sum() > 10
    assert np.all(system.start_pw[~touching, 1] == 0.0)
    # at the start itself the tangential springs are unstretched: no friction force
    f_with = np.zeros_like(x)
    kern.ring_energy_forces(x, f_with, *system)
    f_without = np.zeros_like(x)
    kern.ring_energy_forces(x, f_without, *system._replace(mu_pp=0.0, mu_pw=0.0))
    assert np.array_equal(f_with, f_without)
