"""The ring with one disk per cell in the FEM (multiscale.fem.ring), coarse meshes."""

from __future__ import annotations

import numpy as np
import pytest

from multiscale.fem.ring import (
    RingSetup,
    build_ring,
    compare_ring,
    dem_ring_ramp,
    hand_estimate,
    ring_pressure_ramp,
    write_ring,
)

PRESSURES = [0.005, 0.01]


@pytest.fixture(scope="module")
def empty_sector():
    fem = build_ring(RingSetup())
    return fem, ring_pressure_ramp(fem, PRESSURES, keep_fields=False)


@pytest.fixture(scope="module")
def empty_full():
    fem = build_ring(RingSetup(full=True))
    return fem, ring_pressure_ramp(fem, PRESSURES, keep_fields=False)


@pytest.fixture(scope="module")
def disk_sector():
    fem = build_ring(RingSetup(diameter_mm=45.0))
    return fem, ring_pressure_ramp(fem, PRESSURES)


def test_the_full_ring_is_held_without_load_and_keeps_its_symmetry(empty_full):
    fem, curve = empty_full
    applied = np.abs(fem.nodal_pressure_forces(PRESSURES[-1])).max()
    assert len(fem.fixed) == 3
    assert np.abs(curve.reaction_n).max() < 1e-6 * applied
    assert np.abs(curve.resultant_n).max() < 1e-9 * applied
    assert curve.symmetry_error.max() < 1e-6


def test_the_sector_is_the_full_ring(empty_sector, empty_full):
    sector, full = empty_sector[1], empty_full[1]
    assert empty_sector[0].n_unknowns < empty_full[0].n_unknowns / 20
    np.testing.assert_allclose(sector.cavity_area_mm2, full.cavity_area_mm2, rtol=1e-9)
    np.testing.assert_allclose(sector.area_strain[1:], full.area_strain[1:], rtol=1e-6)


def test_the_empty_ring_is_linear_and_near_the_hinged_frame(empty_sector):
    curve = empty_sector[1]
    b = curve.bulk_modulus()
    np.testing.assert_allclose(b, b[-1], rtol=1e-3)  # linear elasticity, no contact
    estimate = hand_estimate()["empty"]
    # the frame of bars with corner springs leaves out the walls' bending and the hubs'
    # size (docs/fem_ring.md): within a factor of 5
    assert estimate / 5.0 < b[-1] < estimate * 5.0


def test_with_disks_each_disk_is_held_by_its_two_contacts(disk_sector):
    fem, curve = disk_sector
    outer = curve.contact_forces_n["cell 0-outer 1"]
    inner = curve.contact_forces_n["cell 0-inner"]
    assert np.all(outer[1:] > 0.1)
    np.testing.assert_allclose(outer[1:], inner[1:], rtol=1e-3)
    others = [v for k, v in curve.contact_forces_n.items() if "outer 1" not in k
              and "inner" not in k]
    assert np.abs(others).max() < 1e-6 * outer[-1]


def test_a_disk_bends_the_inner_wall_into_the_cavity(disk_sector, empty_sector):
    # the disk carries the outer wall's load onto the middle of the inner wall: the
    # cavity shrinks more than the empty ring's, B falls (docs/fem_ring.md)
    b_disk, b_empty = disk_sector[1].bulk_modulus()[-1], empty_sector[1].bulk_modulus()[-1]
    assert b_disk < 0.5 * b_empty
    estimate = hand_estimate(diameter_mm=45.0)
    # between the inner wall pinned node to node and sprung on its necks
    assert estimate["pinned"] < b_disk < estimate["sprung"]


def test_the_ring_writes_its_curve_and_fields(disk_sector, tmp_path):
    files = write_ring(disk_sector[1], tmp_path, "ring45")
    assert [f.name for f in files] == ["ring45.csv", "ring45.pvd"]
    assert len(list(tmp_path.glob("ring45_*.vtu"))) == len(PRESSURES)


@pytest.mark.slow
def test_the_full_ring_with_disks_is_the_sector():
    pressures = [0.0035, 0.007]
    full = ring_pressure_ramp(build_ring(RingSetup(diameter_mm=45.0, full=True)), pressures,
                              keep_fields=False)
    sector = ring_pressure_ramp(build_ring(RingSetup(diameter_mm=45.0)), pressures,
                                keep_fields=False)
    # measured: 185 341 unknowns, 27 and 17 factorisations, 270 s; strains equal to 5
    # digits; the cells' displacements differ by 1.3 % of the largest (the ring's soft
    # twist, which the sector excludes, settles only to the residual's tolerance)
    assert np.abs(full.reaction_n).max() < 1e-6
    assert full.symmetry_error.max() < 0.05
    np.testing.assert_allclose(full.area_strain[1:], sector.area_strain[1:], rtol=1e-4)
    outer = [v for k, v in full.contact_forces_n.items() if k.endswith("-outer 1")]
    np.testing.assert_allclose(outer, [sector.contact_forces_n["cell 0-outer 1"]] * 16,
                               rtol=1e-3)


@pytest.mark.slow
@pytest.mark.parametrize("diameter", [0.0, 45.0])
def test_fem_and_dem_rings_compare(diameter):
    pressures = [0.005, 0.01, 0.015, 0.02]
    fem = ring_pressure_ramp(build_ring(RingSetup(diameter_mm=diameter)), pressures,
                             keep_fields=False)
    dem = dem_ring_ramp(diameter, pressures)
    comparison = compare_ring(fem, dem)
    assert comparison.unbuckled[1]
    assert np.all(np.isfinite(comparison.ratio))


# ------------------------------------------------------------------------- the cord
def _hull_perimeter(points):
    from scipy.spatial import ConvexHull

    x = points[ConvexHull(points).vertices]
    return float(np.sum(np.linalg.norm(np.roll(x, -1, axis=0) - x, axis=1)))


def test_the_cord_is_minus_the_gradient_of_tension_times_its_length(empty_full):
    """The cord's forces on the whole ring: no resultant, and their work on any small
    motion of the outer face is minus T times the change of the hull's perimeter (to
    second order in the motion), so they press only where the cord touches."""
    fem = empty_full[0]
    tension = 10.0
    forces = fem.nodal_cord_forces(tension)
    outer = np.unique(fem.face_edges)
    p = fem.model.points[outer]
    assert np.abs(forces.sum(axis=0)).max() < 1e-12 * tension
    touched = np.flatnonzero(np.linalg.norm(forces, axis=1) > 0.0)
    assert len(touched) == 16 * 7  # the hub faces' outermost nodes, 7 per sector
    assert set(touched) <= set(outer)
    rng = np.random.default_rng(0)
    direction = rng.normal(0.0, 1.0, p.shape)
    errors, works = [], []
    for scale in (1e-5, 1e-6):
        change = _hull_perimeter(p + scale * direction) - _hull_perimeter(p)
        works.append(float(np.sum(forces[outer] * scale * direction)))
        errors.append(abs(works[-1] + tension * change))
    # the rest is the perimeter's second-order change (the hub faces' short hull edges
    # make it large): it falls as the motion squared
    assert errors[1] < 1e-2 * abs(works[1])
    assert errors[0] / errors[1] > 30.0


def test_the_sector_under_the_cord_is_the_full_ring(empty_sector, empty_full):
    """The cyclic sector carries 1/16 of the cord (a hub halved by a cut takes half its
    force) and gives the whole ring's area strain under it."""
    sector_fem, full_fem = empty_sector[0], empty_full[0]
    radial = []
    for fem in (sector_fem, full_fem):
        f = fem.nodal_cord_forces(1.0)
        p = fem.model.points
        radial.append(-np.sum(f * p / np.linalg.norm(p, axis=1)[:, None]) * fem.sectors)
    np.testing.assert_allclose(radial[0], radial[1], rtol=1e-12)
    np.testing.assert_allclose(radial[1], 2.0 * np.pi, rtol=1e-3)  # a 112-gon's turning
    curves = [ring_pressure_ramp(fem, PRESSURES, keep_fields=False, load="cord")
              for fem in (sector_fem, full_fem)]
    np.testing.assert_allclose(curves[0].area_strain[1:], curves[1].area_strain[1:], rtol=1e-6)
    # the empty ring is linear: its B the same at every pressure
    b = curves[0].bulk_modulus()
    np.testing.assert_allclose(b, b[-1], rtol=1e-3)


# ---------------------------------------------------------------- large rotations
def test_the_large_rotation_ring_tends_to_the_linear_one():
    """The neo-Hookean ring's small-load limit is the linear ring: the area strains'
    ratio departs from 1 by a term linear in P (the first geometric one; doubling P
    doubles it), 1e-3 at 2e-5 MPa."""
    pressures = [2e-5, 4e-5]
    strains = [ring_pressure_ramp(build_ring(RingSetup(large_rotations=lr)), pressures,
                                  keep_fields=False, load="cord").area_strain[1:]
               for lr in (True, False)]
    departure = 1.0 - strains[0] / strains[1]
    assert np.all(np.abs(departure) < 5e-3)
    assert departure[1] / departure[0] == pytest.approx(2.0, rel=0.02)


def test_the_empty_ring_snaps_at_its_hubs_under_the_cord_as_the_closed_form_says():
    """With large rotations the empty ring under the cord gives way where the hand
    estimate of its hubs says (P_c = k_theta / (d R h) = 0.028 MPa). Before, its cavity
    barely changes (area strain 1e-5, turning negative from 0.014 MPa: the hubs turning
    open it ever faster, the approach to a limit point); between 0.028 and 0.0315 MPa it
    shrinks at once by 2e-3, 15 times any step before, and the ring then is 20 times
    softer than the linear ring (B ~ 10 against 227 MPa). The linear FEM cannot show it
    (its B is the same at every pressure)."""
    from multiscale.fem.ring import hub_buckling_pressure

    pressures = [round(0.0035 * k, 4) for k in range(1, 13)]
    curve = ring_pressure_ramp(build_ring(RingSetup(large_rotations=True)), pressures,
                               keep_fields=False, load="cord")
    strain = curve.area_strain[1:]
    jump = int(np.argmax(np.abs(np.diff(strain)))) + 1
    before, after = pressures[jump - 1], pressures[jump]
    assert (before, after) == (0.028, 0.0315)
    steps = np.abs(np.diff(strain))
    assert steps[jump - 1] > 10.0 * steps[: jump - 1].max()
    assert strain[jump] > 1e-3
    closed = hub_buckling_pressure()
    assert 0.9 * closed < after and before < 1.2 * closed
    soft = np.diff(pressures[jump:]) / np.diff(strain[jump:])
    assert np.all((5.0 < soft) & (soft < 20.0))
