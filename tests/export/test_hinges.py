"""Hinge layout and the footprint's closed-form area, against OpenCASCADE."""

import math

import gmsh
import numpy as np
import pytest

from multiscale.errors import GeometryError
from multiscale.export import HingeLayout, _occ
from multiscale.geometry import Ring


def _occ_area(layout):
    with _occ.occ_model("area"):
        face = _occ.footprint_face(layout)
        gmsh.model.occ.synchronize()
        return sum(gmsh.model.occ.getMass(2, t) for _, t in face)


@pytest.mark.parametrize("ring", [Ring(n_cells=4), Ring(n_cells=6, outer_segments=2,
                                                          hinge_thickness=1.0)])
def test_closed_form_area_matches_the_occ_face(ring):
    layout = HingeLayout(ring)
    assert _occ_area(layout) == pytest.approx(layout.footprint_area, rel=1e-9)


def test_notch_area_and_necks_without_notch():
    ring = Ring(n_cells=4, hinge_fillet_radius=0.5)
    layout = HingeLayout(ring)
    d = (2.0 - 0.6) / 2
    assert layout.notch_area == pytest.approx(d * 4.0 - 2 * (1 - math.pi / 4) * 0.25)
    flat = HingeLayout(Ring(n_cells=4, hinge_thickness=2.0))
    assert flat.n_notches == 0 and flat.footprint_area == pytest.approx(flat.thick_wall_area)


def test_hinges_too_long_for_the_walls_is_one_clear_error():
    with pytest.raises(GeometryError, match="hinge_length 8 mm is too long to draw"):
        HingeLayout(Ring(hinge_length=8.0))


def test_notches_clear_of_the_hub_zone():
    layout = HingeLayout(Ring())
    starts = layout.notch_starts
    zones = layout.zone_radii[layout.ring.bonds]
    assert np.all(starts > zones)
    assert np.all(starts == layout.ring.hinge.offset_mm)  # one hinge for every wall end
