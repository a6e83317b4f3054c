"""The ring DEM: forces are minus the gradient, internal forces balance, stiffness, fills."""

import json

import numpy as np
import pytest

from multiscale.calibration import Calibration
from multiscale.dem.packing import Packing, write_packings
from multiscale.errors import ConfigError, ParameterError, RingCollapseError
from multiscale.geometry import Ring
from multiscale.ring import PART_NAMES, Fill, Load, Stiffness, kernel_load
from multiscale.ring.fill import packing_on_cell

from .conftest import build_ideal


def two_disk_packing(ring: Ring, radii=(11.0, 13.0)) -> Packing:
    """Two overlapping disks of different radii in cell 0 (hand-made, not jammed)."""
    centre, _ = ring.cell.free_region.inscribed_circle()
    axis = ring.cell.centerline.vertices[2] - ring.cell.centerline.vertices[5]
    axis /= np.linalg.norm(axis)
    pos = [centre - 10.5 * axis, centre + 10.5 * axis]
    return Packing(positions_mm=pos, radii_mm=list(radii), phi=0.3,
                   cell_vertices_mm=ring.cell.centerline.vertices,
                   wall_thickness_mm=ring.wall_thickness)


@pytest.fixture(scope="module")
def packed(tmp_path_factory):
    ring = Ring()
    path = tmp_path_factory.mktemp("pk") / "packings.json"
    write_packings(path, [two_disk_packing(ring)])
    stiff = Stiffness.default(k_theta_nmm_per_rad=50.0)
    return build_ideal(ring, Fill.parse(f"{path}:0"), stiff)


def perturbed(model, seed=0, scale=0.3):
    rng = np.random.default_rng(seed)
    return model.initial_state() + rng.normal(scale=scale, size=(model.n_nodes + model.n_disks, 2))


def test_fill_maps_the_packing_onto_every_cell(packed):
    ring = packed.ring
    assert packed.n_disks == 2 * ring.n_cells
    x = packed.initial_state()
    for k in range(ring.n_cells):
        inside = ring.cells[k].free_region.contains(x[ring.n_nodes:][packed.disk_cells == k])
        assert inside.all()
    # the pairs are only within cells
    pp, pw = packed.candidate_pairs
    assert np.all(packed.disk_cells[pp[:, 0]] == packed.disk_cells[pp[:, 1]])
    for d, b in pw:
        assert b in ring.cell_bonds[packed.disk_cells[d]]


def test_a_packing_of_another_cell_is_rejected():
    ring = Ring()
    other = Ring(inner_radius=100.0)
    with pytest.raises(ConfigError, match="different cell"):
        packing_on_cell(other, two_disk_packing(ring), 0)


@pytest.mark.parametrize("load", [Load(), Load(pressure_mpa=0.03), Load(cord_tension_n=20.0)])
def test_forces_are_minus_the_gradient(packed, load):
    x = perturbed(packed)
    kl = kernel_load(packed, load)
    u, parts, f = packed.energy_and_forces(x, kl)
    assert parts[PART_NAMES.index("contact")] > 0 and parts[PART_NAMES.index("hinge")] > 0
    h = 1e-6
    flat = x.reshape(-1)
    rng = np.random.default_rng(1)
    for i in rng.choice(flat.size, 40, replace=False):
        xp, xm = flat.copy(), flat.copy()
        xp[i] += h
        xm[i] -= h
        fd = -(packed.energy_and_forces(xp, kl)[0] - packed.energy_and_forces(xm, kl)[0]) / (2 * h)
        assert fd == pytest.approx(f.reshape(-1)[i], rel=1e-5, abs=1e-5 * (1 + abs(u)) ** 0.5)


def test_shear_force_and_fixed_nodes(packed):
    from multiscale.ring import ShearSetup

    x = perturbed(packed)
    setup = ShearSetup.at(packed, x, control="force")
    kl = kernel_load(packed, Load(shear_force_n=4.0), setup)
    _, parts0, f0 = packed.energy_and_forces(x, kernel_load(packed, Load()))
    _, parts, f = packed.energy_and_forces(x, kl)
    assert np.all(f[list(setup.fixed_nodes)] == 0.0)
    extra = f[list(setup.loaded_nodes)] - f0[list(setup.loaded_nodes)]
    assert np.allclose(extra, 2.0 * np.array(setup.direction))
    assert parts[PART_NAMES.index("shear")] == pytest.approx(
        -4.0 * setup.displacement(x), abs=1e-12)


def test_internal_forces_balance(packed):
    """Newton's third law: no net force and no net torque from bonds, hinges, contacts."""
    x = perturbed(packed, seed=3)
    _, _, f = packed.energy_and_forces(x)
    assert np.abs(f.sum(axis=0)).max() < 1e-9 * np.abs(f).max()
    torque = np.sum(x[:, 0] * f[:, 1] - x[:, 1] * f[:, 0])
    assert abs(torque) < 1e-9 * np.abs(f).max() * 150.0


@pytest.mark.parametrize("load", [Load(pressure_mpa=0.05), Load(cord_tension_n=30.0)])
def test_pressure_and_cord_exert_no_net_force_or_torque(packed, load):
    x = perturbed(packed, seed=4)
    f_load = (packed.energy_and_forces(x, kernel_load(packed, load))[2]
              - packed.energy_and_forces(x)[2])
    assert np.abs(f_load.sum(axis=0)).max() < 1e-9
    assert abs(np.sum(x[:, 0] * f_load[:, 1] - x[:, 1] * f_load[:, 0])) < 1e-7


def test_cord_touches_everywhere_on_the_design_ring(packed):
    length, f = packed.cord(packed.initial_state())
    assert f == pytest.approx(1.0, abs=1e-12)
    assert length == pytest.approx(packed.ring.n_cells * packed.ring.outer_segments
                                   * packed.ring.bond_lengths[packed.ring.outer_bond(0)])


def test_stiffness_from_calibration_file(tmp_path):
    cal = Calibration.default(k_theta_nmm_per_rad=12.0)
    path = cal.to_json(tmp_path / "cal.json")
    st = Stiffness.from_file(path, k_pp_n_per_mm=100.0)
    assert st.k_theta_nmm_per_rad == 12.0 and st.k_pp_n_per_mm == 100.0
    assert st.wall_axial_rigidity_n == cal.wall_axial_rigidity_n
    assert st.youngs_modulus_mpa == cal.particle_youngs_modulus_mpa
    assert Stiffness.from_dict(json.loads(json.dumps(st.to_dict()))) == st
    with pytest.raises(ConfigError, match="does not exist"):
        Stiffness.from_file(tmp_path / "missing.json")
    with pytest.raises(ParameterError, match="k_theta"):
        Stiffness.default(k_theta_nmm_per_rad=-1.0)


def test_stiffness_errors_name_the_value_and_its_unit():
    """Issue 10: ``--k-pp -1`` said "must be a positive length in mm"."""
    with pytest.raises(ParameterError, match=r"k_pp_n_per_mm must be > 0 N/mm, got -1\.0"):
        Stiffness.default(k_pp_n_per_mm=-1.0)
    with pytest.raises(ParameterError, match="wall_axial_rigidity_n must be > 0 N,"):
        Stiffness.default(wall_axial_rigidity_n=0.0)
    with pytest.raises(ParameterError, match="youngs_modulus_mpa must be > 0 MPa"):
        Stiffness.default(youngs_modulus_mpa=-3.5e3)
    with pytest.raises(ParameterError, match="unknown key.*'k_p'.*valid keys are"):
        Stiffness.default(k_p=3.0)
    record = Stiffness.default().to_dict()
    with pytest.raises(ConfigError, match="stiffness record: unknown key.*'extra'"):
        Stiffness.from_dict({**record, "extra": 1})
    with pytest.raises(ConfigError, match="k_pb_n_per_mm must be > 0 N/mm"):
        Stiffness.from_dict({**record, "k_pb_n_per_mm": -2.0})


def test_wall_stiffness_from_rigidity_or_one_value():
    ring = Ring()
    st = Stiffness.default()
    assert np.allclose(st.bond_stiffness(ring.bond_lengths) * ring.bond_lengths,
                       st.wall_axial_rigidity_n)
    st2 = Stiffness.default(wall_n_per_mm=1000.0)
    assert np.all(st2.bond_stiffness(ring.bond_lengths) == 1000.0)


@pytest.mark.parametrize("text, kind", [("empty", "empty"), ("disk:44.5", "single"),
                                        ("random:25", "random"), ("a/packings.json:1", "packing")])
def test_fill_short_forms(text, kind):
    assert Fill.parse(text).kind == kind


def test_bad_fills():
    with pytest.raises(ParameterError, match="diameter"):
        Fill.parse("disk:big")
    with pytest.raises(ParameterError, match="does not fit"):
        build_ideal(fill="disk:60")


def test_single_disks_sit_in_their_cells():
    model = build_ideal(fill="disk:44")
    x = model.initial_state()
    for k in range(model.ring.n_cells):
        centre = x[model.n_nodes + k]
        assert model.ring.cells[k].free_region.contains(centre[None, :], margin=21.9).all()


def test_random_fill_jams_every_cell_separately():
    pytest.importorskip("multiscale.dem.jamming", reason="jamming lands with issue 3")
    ring = Ring(n_cells=4, outer_segments=3)
    model = build_ideal(ring, Fill.parse("random:5", seed=7))
    assert model.n_disks == 20 and len(set(model.cell_seeds)) == 4
    again = build_ideal(ring, Fill.parse("random:5", seed=7))
    assert np.array_equal(model.disk_positions_mm, again.disk_positions_mm)
    model.check(model.initial_state())


def test_collapse_is_detected(packed):
    x = packed.initial_state()
    bad = x.copy()
    bad[packed.n_nodes] = bad[packed.ring.n_cells + 20]  # a disk onto an outer node elsewhere
    with pytest.raises(RingCollapseError, match="disk 0 of cell 0"):
        packed.check(bad, where="step 3")
    crossed = x.copy()
    crossed[0] = [180.0, 5.0]  # inner node 0 pushed beyond the outer wall
    with pytest.raises(RingCollapseError, match="step 4"):
        packed.check(crossed, where="step 4")
    packed.check(x)
