"""Friction of the ring: Coulomb contacts with tangential history, turning disks, the sheet.

Closed forms on one contact (stick with the spring k_t = kappa k_n, slide at mu F_n, roll
without sliding), the energy balance of a load cycle (work = stored + dissipated, the
dissipation >= 0 at every step, the balance converging as the steps are refined), the
balance of linear and angular momentum of the friction forces (Newton's third law with
the torques), the substrate's Coulomb drag, and the frictionless limit.
"""

import numpy as np
import pytest

from multiscale.dem.fire import FireParams
from multiscale.errors import ConvergenceError, ParameterError
from multiscale.ring import Friction, FrictionState, RingModel, Stiffness, bulk_loads, quasi_static
from multiscale.ring import _kernels as kern
from multiscale.ring._friction import contact_start, friction_forces
from multiscale.ring.friction import (
    PAPER_SLIDING_FORCE_N,
    SUBSTRATE_MU,
    mindlin_ratio,
    printed_mass_g,
    weights_n,
)
from multiscale.ring.loads import KernelLoad
from multiscale.ring.structure import AsBuilt

R = 10.0          # disk radius, mm
HALF_T = 1.0      # half the wall thickness, mm
K_N = 1000.0      # linear contact stiffness, N/mm
KAPPA = mindlin_ratio()
MU = 0.4
FN = 20.0         # normal force, N


# ---------------------------------------------------------- one hand-built contact
def _system(walls_y, x, free, slide=(), force=(0.0, 0.0), mu=MU):
    """Horizontal walls (one segment each, at heights ``walls_y``), one disk (row 2 x
    len(walls)), its arc coordinate in the next row: the kernel's record, no history."""
    n_walls = len(walls_y)
    n_nodes = 2 * n_walls
    bonds = np.array([(2 * w, 2 * w + 1) for w in range(n_walls)], dtype=np.int64)
    pw = np.array([(0, w) for w in range(n_walls)], dtype=np.int64)
    none2, none = np.zeros((0, 2), dtype=np.int64), np.zeros(0, dtype=np.int64)
    slide = np.asarray(slide, dtype=np.int64)
    return _from(kern.RingSystem(
        n_nodes, bonds, np.full(n_walls, 100.0), np.full(n_walls, 1e5), none2.reshape(0, 3),
        np.zeros(0), np.zeros(0), 0, np.array([R]), HALF_T,
        none2, np.zeros(0), 2.0, pw, np.arange(n_walls), np.full(n_walls, K_N * R**2), 2.0,
        none2, 0.0, 2.0, x[:n_nodes].copy(), np.inf, none, 0.0, 0.0,
        np.array([n_nodes], dtype=np.int64), np.array([force], dtype=float),
        x[[n_nodes]].copy(), slide, np.tile([1.0, 0.0], (len(slide), 1)), free,
        np.zeros(kern.PARTS_BUFFER), n_nodes + 1, 0.0, mu, KAPPA, x.copy(), np.zeros(0),
        np.zeros(n_walls), np.zeros((0, 2)), np.zeros((0, 2)), np.zeros((0, 2))), x, None)


def _from(system, x0, ut_pw):
    """``system`` with its step starting at ``x0`` with the elongations ``ut_pw`` (None:
    those it has), the contacts' start (:func:`contact_start`) with it."""
    s = system
    start_pp, start_pw = contact_start(x0, s.n_nodes, s.radii, s.half_t, s.bonds, s.pp,
                                       s.eps_pp, s.alpha_pp, s.pw, s.eps_pw, s.alpha_pw,
                                       s.kappa, s.pw_group, s.n_groups)
    return s._replace(x0=x0.copy(), ut_pw=s.ut_pw if ut_pw is None else ut_pw,
                      start_pp=start_pp, start_pw=start_pw)


def _relax(system, x):
    x = x.copy()
    v = np.zeros_like(x)
    f = np.zeros_like(x)
    fire = FireParams(dt=0.1, dt_max_factor=10.0)
    scalars = fire.initial_scalars(fire.dt / np.sqrt(4 * K_N))
    run = kern.ring_fire(system, x, v, f, scalars, fire.kernel_params(), 1e-9, 2_000_000)
    assert run[2] == 0, "FIRE did not converge"
    return x


def _update(system, x):
    """The history at ``x`` and the dissipation of the step from ``system.x0``."""
    new_pw = np.zeros_like(system.ut_pw)
    stored, lost = friction_forces(
        x, np.zeros_like(x), system.n_nodes, system.rot0, system.radii, system.half_t,
        system.bonds, system.pp, system.eps_pp, system.alpha_pp, system.pw, system.pw_live,
        system.eps_pw, system.alpha_pw, system.mu_pp, system.mu_pw, system.kappa, system.x0,
        system.ut_pp, system.ut_pw, system.sub_cap, system.sub_k, system.anchor,
        system.start_pp, system.start_pw, True, True, system.ut_pp, new_pw, system.anchor,
        system.pw_group, system.n_groups)
    return new_pw, stored, lost


def _pull(path_mm):
    """A disk pressed by FN on a fixed wall, turning held, dragged along it by its centre
    through ``path_mm``: per step (tangential force on the disk's grip, stored, lost)."""
    x = np.array([[-100.0, 0.0], [100.0, 0.0], [0.0, HALF_T + R - FN / K_N], [0.0, 0.0]])
    free = np.array([0.0, 0.0, 1.0, 0.0])
    system = _system([0.0], x, free, slide=[2], force=(0.0, -FN))
    out = []
    for u in path_mm:
        x[2, 0] = u
        x = _relax(system, x)
        f = np.zeros_like(x)
        kern.ring_energy_forces(x, f, *system._replace(slide_nodes=np.zeros(0, np.int64),
                                                      slide_dirs=np.zeros((0, 2))))
        ut, stored, lost = _update(system, x)
        out.append((-f[2, 0], stored, lost))
        system = _from(system, x, ut)
    return np.array(out)


def test_a_pressed_disk_sticks_then_slides_at_mu_times_the_normal_force():
    k_t = KAPPA * K_N
    slip = MU * FN / k_t
    u = np.linspace(0.0, 3.0 * slip, 31)
    grip, stored, lost = _pull(u).T
    stick = u < slip * (1 - 1e-9)
    # the grip holds the contact's tangential force: k_t u while it sticks, mu F_n after
    assert grip[stick] == pytest.approx(k_t * u[stick], rel=1e-6, abs=1e-9)
    assert grip[~stick] == pytest.approx(MU * FN, rel=1e-9)
    assert stored[stick] == pytest.approx(0.5 * k_t * u[stick] ** 2, rel=1e-6, abs=1e-12)
    assert np.all(lost[stick] == 0.0)
    # sliding: each step dissipates mu F_n times its slip
    du = np.diff(u)[~stick[1:]]
    assert np.sum(lost) == pytest.approx(MU * FN * (u[-1] - slip), rel=1e-6)
    assert lost[~stick][1:] == pytest.approx(MU * FN * du[1:], rel=1e-6)


@pytest.mark.parametrize("n", [10, 40])
def test_the_work_of_a_load_cycle_is_stored_plus_dissipated(n):
    """Out and back and out the other way: W = U_end - U_start + D, to the trapezoidal
    rule's error at the kinks of the force (stick to slide), which falls as 1/n."""
    slip = MU * FN / (KAPPA * K_N)
    path = np.concatenate([np.linspace(0, 2.5 * slip, n + 1), np.linspace(2.5 * slip, -2.5 * slip,
                                                                          2 * n + 1)[1:],
                           np.linspace(-2.5 * slip, 0, n + 1)[1:]])
    grip, stored, lost = _pull(path).T
    work = np.sum(0.5 * (grip[1:] + grip[:-1]) * np.diff(path))
    assert np.all(lost >= 0.0)
    residual = work - (stored[-1] - stored[0]) - lost[1:].sum()
    # bound: at each of the 3 kinks the trapezoid misses at most k_t du^2 / 2
    du = 2.5 * slip / n
    assert abs(residual) <= 3 * 0.5 * KAPPA * K_N * du**2
    # the loop dissipates: 4 slides of 1.5 slip... at mu F_n
    # slides: 1.5 slip out, 3 slip across (after 2 slip of elastic reversal), 0.5 back
    assert lost.sum() == pytest.approx(MU * FN * 5.0 * slip, rel=1e-6)


def test_a_disk_between_walls_moved_apart_rolls_without_sliding():
    gap = R - 0.05  # each wall's face pressed 0.05 mm into the disk
    x = np.array([[-100.0, -gap - HALF_T], [100.0, -gap - HALF_T],
                  [-100.0, gap + HALF_T], [100.0, gap + HALF_T], [0.0, 0.0], [0.0, 0.0]])
    free = np.array([0, 0, 0, 0, 1, 1], dtype=float)
    system = _system([-gap - HALF_T, gap + HALF_T], x, free)
    ut = np.zeros(2)
    total = 0.0
    for u in np.linspace(0.0, 5.0, 11)[1:]:
        x1 = x.copy()
        x1[0:2, 0] = x[0:2, 0] - 0.5   # bottom wall to the left
        x1[2:4, 0] = x[2:4, 0] + 0.5   # top wall to the right
        x1 = _relax(_from(system, x, ut), x1)
        ut, _, lost = _update(_from(system, x, ut), x1)
        total += lost
        x = x1
        # the centre stays, the disk turns clockwise by u / gap (its surface, pressed in
        # to the walls' faces, moves with each wall): nothing slides
        assert x[4] == pytest.approx([0.0, 0.0], abs=1e-7)
        assert x[5, 0] / R == pytest.approx(-u / gap, rel=1e-7)
    assert total == 0.0
    assert np.abs(ut).max() < 1e-7


def test_friction_forces_conserve_momentum_and_angular_momentum():
    """On any state with any history: the contact forces sum to zero, and so do their
    torques about the origin plus the disks' own (R times the arc forces)."""
    model = RingModel.build(fill="studies/packings/N7/packings.json:0",
                            stiffness=Stiffness.default(),
                            friction=Friction(substrate_mu=0.0))
    rng = np.random.default_rng(3)
    x0 = model.initial_state()
    x0[model.n_nodes: model.n_nodes + model.n_disks] *= 1.004  # pushed out onto the walls
    x = x0 + rng.normal(0.0, 0.02, x0.shape)
    pp, pw = model.candidate_pairs
    history = FrictionState(x0, rng.normal(0, 0.01, len(pp)), rng.normal(0, 0.01, len(pw)),
                            np.zeros_like(x0))
    sy = model.system(KernelLoad(), model.wall_contacts(x), history)
    f_fric = np.zeros_like(x)
    friction_forces(x, f_fric, sy.n_nodes, sy.rot0, sy.radii, sy.half_t, sy.bonds, sy.pp,
                    sy.eps_pp, sy.alpha_pp, sy.pw, sy.pw_live, sy.eps_pw, sy.alpha_pw, sy.mu_pp,
                    sy.mu_pw, sy.kappa, sy.x0, sy.ut_pp, sy.ut_pw, sy.sub_cap, sy.sub_k,
                    sy.anchor, sy.start_pp, sy.start_pw, True, False, sy.ut_pp, sy.ut_pw,
                    sy.anchor, sy.pw_group, sy.n_groups)
    n = model.n_nodes + model.n_disks
    arcs = f_fric[n:].reshape(-1)[: model.n_disks]
    assert np.abs(arcs).max() > 1.0  # the springs do pull
    scale = np.abs(f_fric).max()
    assert np.abs(f_fric[:n].sum(axis=0)).max() < 1e-9 * scale * n
    torque = np.sum(x[:n, 0] * f_fric[:n, 1] - x[:n, 1] * f_fric[:n, 0])
    torque += np.sum(model.radii_mm * arcs)
    assert abs(torque) < 1e-12 * scale * n * np.abs(x).max()


# ------------------------------------------------------------------ the substrate
def _empty_on_sheet():
    return RingModel.build(stiffness=Stiffness.default(), friction=Friction(mu_pp=0, mu_pw=0))


@pytest.mark.parametrize("share", [0.5, 1.5])
def test_the_sheet_holds_a_push_below_its_coulomb_limit_and_lets_the_ring_slide_above(share):
    """A push on every part proportional to its weight (the sheet tilted): below mu_s it is
    balanced by the drag after a uniform stick displacement, above it nothing holds."""
    model = _empty_on_sheet()
    fr = model.friction
    nodes, _ = weights_n(model, fr.infill)
    x = model.initial_state()
    push = np.zeros((model.n_nodes, 2))
    push[:, 0] = share * fr.substrate_mu * nodes
    load = KernelLoad(nodes=np.arange(model.n_nodes), forces=push, reference=x.copy())
    if share < 1.0:
        res = model.relax(x, load, force_tolerance_n=1e-9)
        shift = res.x - x
        assert shift[:, 0] == pytest.approx(share * fr.stick_mm, rel=1e-4)
        assert np.abs(shift[:, 1]).max() < 1e-6 * fr.stick_mm
        drag = model.energy_and_forces(res.x, history=FrictionState.fresh(model, x))[2]
        assert drag[:, 0].sum() == pytest.approx(-push[:, 0].sum(), rel=1e-6)
    else:
        # at any displacement the drag is capped: the net force never vanishes
        for d in (0.1, 1.0, 10.0):
            fresh = FrictionState.fresh(model, x)
            f = model.energy_and_forces(x + [d, 0.0], load, history=fresh)[2]
            # to the round-off of the stiff bonds on a translated ring (1e5 N/mm x 1e-14 mm)
            assert f[:, 0] == pytest.approx((share - 1.0) * fr.substrate_mu * nodes, abs=1e-9)
        with pytest.raises(ConvergenceError):
            model.relax(x, load, max_steps=20_000, fire=FireParams())


def test_the_sheets_mu_is_the_papers_sliding_force_over_the_printed_weight():
    model = RingModel.build(fill="studies/packings/N7/packings.json:0",
                            stiffness=Stiffness.default(), friction=Friction())
    nodes, disks = weights_n(model, 0.2)
    total = nodes.sum() + disks.sum()
    assert SUBSTRATE_MU * total == pytest.approx(PAPER_SLIDING_FORCE_N, abs=0.01)
    # the walls' weight is the printed volume of their centre-line length, nearly solid
    length = model.structure.rest_lengths_mm.sum()
    t, h = model.ring.wall_thickness, model.ring.height
    assert nodes.sum() == pytest.approx(length * t * h * 1.24e-3 * 9.81e-3, rel=0.05)


def test_printed_mass_is_solid_for_thin_parts_and_infill_inside_thick_ones():
    solid = 100.0 * 10.0 * 1.24e-3
    assert printed_mass_g(100.0, 1000.0, 10.0, 0.2) == pytest.approx(solid)   # all shell
    big = printed_mass_g(1e6, 4e3, 10.0, 0.2)
    assert big / (1e6 * 10.0 * 1.24e-3) == pytest.approx(0.2 + 0.8 * 1.8 / 10.0, rel=0.01)
    assert printed_mass_g(1e6, 4e3, 10.0, 1.0) == pytest.approx(1e6 * 10.0 * 1.24e-3)


# -------------------------------------------------------------- frictionless limit
def test_friction_adds_nothing_where_nothing_has_moved_yet():
    """At the history's own state the springs are unstretched: the forces are the
    frictionless model's, bit for bit, on every row it has."""
    fill = "studies/packings/N7/packings.json:0"
    plain = RingModel.build(fill=fill, stiffness=Stiffness.default())
    rough = RingModel.build(fill=fill, stiffness=Stiffness.default(),
                            friction=Friction(substrate_mu=0.0))
    x = plain.initial_state()
    x[plain.n_nodes:] *= 1.003
    xr = np.vstack([x, np.zeros((rough.n_rows - len(x), 2))])
    u0, _, f0 = plain.energy_and_forces(x)
    u1, _, f1 = rough.energy_and_forces(xr, history=FrictionState.fresh(rough, xr))
    assert np.array_equal(f1[: len(x)], f0) and np.all(f1[len(x):] == 0.0)
    assert u1 == u0


def test_zero_coefficients_are_the_frictionless_model():
    fill = "disk:45"
    ramps = [quasi_static(RingModel.build(fill=fill, stiffness=Stiffness.default(),
                                          as_built=AsBuilt(segment_length_mm=None),
                                          friction=fr),
                          bulk_loads(20.0, 3, unload=False, kind="cord"))
             for fr in (Friction.none(), Friction(mu_pp=0, mu_pw=0, substrate_mu=0))]
    assert np.array_equal(ramps[0].states, ramps[1].states)
    assert ramps[1].histories == ()


def test_bad_friction_parameters_are_refused():
    with pytest.raises(ParameterError, match="mu_pw"):
        Friction(mu_pw=-0.1)
    with pytest.raises(ParameterError, match="infill"):
        Friction(infill=20)
    with pytest.raises(ParameterError, match="stick_mm"):
        Friction(stick_mm=0)


# ------------------------------------------------------------- the ring's balance
def test_a_frictional_ring_under_a_cord_cycle_balances_its_energy():
    """The 45 mm single-disk ring on the sheet, cord up and down: each step dissipates
    >= 0, and work - stored change - friction's dissipation (snaps) is never below the
    trapezoid's error |dT dL| / 2; the cycle loses energy."""
    model = RingModel.build(fill="disk:45", stiffness=Stiffness.default(), friction=Friction())
    ramp = quasi_static(model, bulk_loads(60.0, 6, unload=True, kind="cord"))
    lost = ramp.column("friction_dissipated_nmm")
    assert np.all(lost >= 0.0) and lost.sum() > 0.0
    t = ramp.column("cord_tension_n")
    length = ramp.column("cord_length_mm")
    bound = 0.5 * np.abs(np.diff(t) * np.diff(length))
    snaps = (ramp.column("dissipated_nmm") - lost)[1:]
    assert np.all(snaps >= -bound - 1e-9)
    assert len(ramp.histories) == len(ramp.steps)
