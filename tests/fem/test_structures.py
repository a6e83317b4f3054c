"""Hinge bending (k_theta) and wall pulling (k_s) against beam and bar formulas."""

import numpy as np
import pytest

from multiscale.fem.experiments import hinge_bend, wall_pull
from multiscale.fem.materials import Material


@pytest.fixture(scope="module")
def hinge(mesh_dir):
    return hinge_bend(mesh_dir=mesh_dir)


def test_hinge_stiffness_is_close_to_the_beam_formula(hinge):
    beam = 3500.0 * 10.0 * 0.6**3 / (12.0 * 3.0)
    # the neck's ends turn inside the stubs: a little softer than a clamped beam
    assert 0.75 * beam < hinge.stiffness < 1.05 * beam


def test_neo_hookean_hinge_agrees_with_the_linear_law_at_small_rotation(hinge, mesh_dir):
    linear = hinge_bend(law="linear", max_rotation_rad=0.03, n_steps=1, mesh_dir=mesh_dir)
    assert hinge.load[0] == pytest.approx(linear.load[0], rel=0.01)
    # the moment is odd in the rotation and grows monotonically
    assert np.all(np.diff(hinge.load) > 0)


def test_hinge_stiffness_scales_with_the_cube_of_the_neck(mesh_dir):
    thin = hinge_bend(hinge_thickness_mm=0.5, max_rotation_rad=0.06, n_steps=2,
                      mesh_dir=mesh_dir)
    thick = hinge_bend(hinge_thickness_mm=0.7, max_rotation_rad=0.06, n_steps=2,
                       mesh_dir=mesh_dir)
    ratio = thick.stiffness / thin.stiffness
    assert ratio == pytest.approx((0.7 / 0.5) ** 3, rel=0.15)


def test_wall_axial_stiffness_is_close_to_springs_in_series(mesh_dir):
    wall = wall_pull(mesh_dir=mesh_dir)
    e, h = 3500.0, 10.0
    series = 1.0 / (3.0 / (e * 0.6 * h) + 17.0 / (e * 2.0 * h))
    assert 0.85 * series < wall.stiffness < 1.0 * series
    # linear: force proportional to extension
    np.testing.assert_allclose(wall.load / wall.displacement, wall.stiffness, rtol=1e-6)


def test_wall_stiffness_is_proportional_to_e(mesh_dir):
    soft = wall_pull(Material(1000.0, 0.35), mesh_dir=mesh_dir)
    stiff = wall_pull(Material(3000.0, 0.35), mesh_dir=mesh_dir)
    assert stiff.stiffness == pytest.approx(3.0 * soft.stiffness, rel=1e-9)
