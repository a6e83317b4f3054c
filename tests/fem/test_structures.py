"""Hinge bending (k_theta) and wall pulling (k_s) of the printed walls, against beam and
bar formulas over the outline's varying section."""

from dataclasses import replace

import numpy as np
import pytest
from scipy.integrate import quad

from multiscale.fem.experiments import hinge_bend, wall_pull
from multiscale.fem.materials import Material
from multiscale.geometry import default_hinge

E, H, T = 3500.0, 10.0, 2.0


@pytest.fixture(scope="module")
def hinge(mesh_dir):
    return hinge_bend(mesh_dir=mesh_dir)


def test_hinge_stiffness_is_close_to_the_beam_formula(hinge):
    beam = default_hinge().beam_stiffness(T, E, H)
    # Euler-Bernoulli over the neck and its fillets, the wall outside rigid: the FEM adds
    # shear and the rotation of the neck's ends inside the full wall, a little softer
    assert 0.9 * beam < hinge.stiffness < 1.0 * beam
    # the fillets make it softer than the neck alone (E h t_h^3 / 12 L_h)
    assert hinge.stiffness < E * H * 0.6**3 / (12 * 3.0)


def test_neo_hookean_hinge_agrees_with_the_linear_law_at_small_rotation(hinge, mesh_dir):
    linear = hinge_bend(law="linear", max_rotation_rad=0.03, n_steps=1, mesh_dir=mesh_dir)
    assert hinge.load[0] == pytest.approx(linear.load[0], rel=0.01)
    # the moment is odd in the rotation and grows monotonically
    assert np.all(np.diff(hinge.load) > 0)


def test_hinge_stiffness_scales_like_the_beam_formula(mesh_dir):
    thin, thick = (replace(default_hinge(), thickness_mm=t) for t in (0.5, 0.7))
    k_thin = hinge_bend(hinge=thin, max_rotation_rad=0.06, n_steps=2, mesh_dir=mesh_dir)
    k_thick = hinge_bend(hinge=thick, max_rotation_rad=0.06, n_steps=2, mesh_dir=mesh_dir)
    ratio = k_thick.stiffness / k_thin.stiffness
    beam = thick.beam_stiffness(T, E, H) / thin.beam_stiffness(T, E, H)
    # shear and the wall around the neck matter more for the thicker neck: within 10 %
    assert ratio == pytest.approx(beam, rel=0.1)
    assert ratio < (0.7 / 0.5) ** 3  # the fillets matter less for the thicker neck


def _bar_series(hinge, length):
    """Springs in series over the wall's varying section, E h t(x) per unit length."""
    end = hinge.notch_end(T)
    points = [hinge.offset_mm, hinge.offset_mm + hinge.fillet(T),
              end - hinge.fillet(T), end]
    per_end = quad(lambda x: 1.0 / float(hinge.thickness_at(T, np.array([x]))[0]), 0.0, end,
                   points=points, limit=200)[0]
    return E * H / (2.0 * per_end + (length - 2.0 * end) / T)


def test_wall_axial_stiffness_is_close_to_springs_in_series(mesh_dir):
    wall = wall_pull(mesh_dir=mesh_dir)
    series = _bar_series(default_hinge(), 20.0)
    # the clamped ends hold the Poisson contraction and the section changes abruptly at
    # the notches: the 1D bar is not exact, but within 10 %
    assert 0.9 * series < wall.stiffness < 1.0 * series
    # linear: force proportional to extension
    np.testing.assert_allclose(wall.load / wall.displacement, wall.stiffness, rtol=1e-6)


def test_wall_stiffness_is_proportional_to_e(mesh_dir):
    soft = wall_pull(Material(1000.0, 0.35), mesh_dir=mesh_dir)
    stiff = wall_pull(Material(3000.0, 0.35), mesh_dir=mesh_dir)
    assert stiff.stiffness == pytest.approx(3.0 * soft.stiffness, rel=1e-9)
