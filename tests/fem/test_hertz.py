"""Contact against closed forms: Hertz half-width and peak pressure, penalty
sensitivity, mesh refinement, and the invariants of the three contact cases."""

import numpy as np
import pytest

from multiscale.fem.experiments import ContactSetup, contact_curve, with_penalty
from multiscale.fem.hertz import disk_diametral_approach
from multiscale.fem.materials import Material

LOADS = [5.0, 20.0, 50.0]


@pytest.fixture(scope="module")
def plates(mesh_dir):
    return contact_curve(ContactSetup(case="disk-plates"), LOADS, mesh_dir=mesh_dir)


def test_half_width_matches_hertz_within_3_percent_at_three_loads(plates):
    error = np.abs(plates.half_width_mm / plates.hertz_half_width_mm - 1.0)
    assert np.all(error < 0.03), error
    # the last node in contact brackets the edge within one element of the contact zone
    edge_error = np.abs(plates.contact_edge_mm / plates.hertz_half_width_mm - 1.0)
    assert np.all(edge_error < 0.15), edge_error


def test_peak_pressure_matches_hertz(plates):
    error = np.abs(plates.peak_pressure_mpa / plates.hertz_peak_pressure_mpa - 1.0)
    assert np.all(error < 0.03), error


def test_force_balance_and_diametral_compression(plates):
    # total approach of the plates against Johnson's diametral compression of a disk
    johnson = disk_diametral_approach(np.asarray(LOADS) / 10.0, 10.0, 3500.0)
    assert np.all(np.abs(plates.approach_mm / johnson - 1.0) < 0.02)


@pytest.mark.parametrize("plane", ["stress", "strain"])
def test_plane_strain_uses_the_plane_strain_modulus(plane, mesh_dir):
    material = Material(3500.0, 0.35, plane)
    setup = ContactSetup(particle=material, wall=material)
    curve = contact_curve(setup, [20.0], mesh_dir=mesh_dir, keep_fields=False)
    assert curve.half_width_mm[0] == pytest.approx(curve.hertz_half_width_mm[0], rel=0.03)


def test_doubling_the_penalty_changes_forces_and_widths_by_less_than_1_percent(plates, mesh_dir):
    stiffer = contact_curve(with_penalty(plates.setup, 2.0), LOADS, mesh_dir=mesh_dir)
    # force control: the same forces; compare approaches (force at given approach) and widths
    assert np.all(np.abs(stiffer.approach_mm / plates.approach_mm - 1.0) < 0.01)
    assert np.all(np.abs(stiffer.half_width_mm / plates.half_width_mm - 1.0) < 0.01)
    assert np.all(np.abs(stiffer.peak_pressure_mpa / plates.peak_pressure_mpa - 1.0) < 0.01)


def _refinement(levels, mesh_dir, force=20.0):
    base = ContactSetup()
    a_hertz = float(base.hertz_half_width(force))
    errors, approaches = [], []
    for grading in levels:
        setup = ContactSetup(grading=grading, mesh_size_mm=a_hertz / grading,
                             far_size_mm=base.far_size() * 4.0 / grading)
        curve = contact_curve(setup, [force], mesh_dir=mesh_dir, keep_fields=False)
        errors.append(abs(curve.half_width_mm[0] / a_hertz - 1.0))
        approaches.append(curve.approach_mm[0])
    return np.array(errors), np.array(approaches)


def test_refinement_half_width_converges_to_hertz(mesh_dir):
    errors, approaches = _refinement([2.0, 4.0, 8.0], mesh_dir)
    assert errors[-1] < 0.01
    assert errors[0] > errors[-1]
    # the approach settles: successive changes shrink
    changes = np.abs(np.diff(approaches))
    assert changes[-1] < changes[0]


@pytest.mark.slow
def test_refinement_study_fine(mesh_dir):
    errors, approaches = _refinement([2.0, 4.0, 8.0, 16.0, 32.0], mesh_dir)
    assert errors[-1] < 0.005
    assert np.all(np.abs(np.diff(approaches))[1:] <= np.abs(np.diff(approaches))[:-1] * 1.1)


def test_two_equal_disks_touch_like_a_disk_on_a_rigid_plate(plates, mesh_dir):
    """Frictionless symmetry: the centre approach of two disks equals one disk's
    diametral compression, and the contact is Hertz's with R* = R/2, E* = E/2."""
    pair = contact_curve(ContactSetup(case="disk-disk"), LOADS, mesh_dir=mesh_dir,
                         keep_fields=False)
    np.testing.assert_allclose(pair.approach_mm, plates.approach_mm, rtol=0.01)
    np.testing.assert_allclose(pair.half_width_mm, pair.hertz_half_width_mm, rtol=0.03)


def test_disk_on_a_pla_wall_is_softer_than_on_a_rigid_plate(plates, mesh_dir):
    wall = contact_curve(ContactSetup(case="disk-wall"), LOADS, mesh_dir=mesh_dir,
                         keep_fields=False)
    np.testing.assert_allclose(wall.half_width_mm, wall.hertz_half_width_mm, rtol=0.03)
    # per-contact overlap on the wall exceeds that on a rigid plate (half the plates' approach)
    assert np.all(wall.approach_mm > plates.approach_mm / 2.0)
    # Hertz: a wall of the same E doubles the compliance of the contact zone -> wider contact
    assert np.all(wall.half_width_mm > plates.half_width_mm)
