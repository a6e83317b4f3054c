"""The hinge outline (lines and arcs), owned by the ring: closed forms and invariants."""

import math
from dataclasses import replace

import numpy as np
import pytest

from multiscale import GeometryError, Ring
from multiscale.geometry import Hinge, default_hinge, polygon_area

T = 2.0


def test_the_default_ring_owns_the_design_hinge():
    ring = Ring()
    assert ring.hinge == Hinge() == default_hinge()
    assert (ring.hinge.thickness_mm, ring.hinge.length_mm) == (ring.hinge_thickness,
                                                              ring.hinge_length)
    # the smallest offset clear of every hub, rounded up to 1 um
    least = float(np.max(ring._smallest_offsets))
    assert least <= ring.hinge.offset_mm < least + 1e-3
    assert np.all(ring.hinge.offset_mm > ring.hub_radii)


@pytest.mark.parametrize("hinge", [Hinge(), Hinge(fillet_radius_mm=0.0),
                                   Hinge(fillet_radius_mm=5.0), Hinge(thickness_mm=T),
                                   Hinge(thickness_mm=1.2, length_mm=1.0, offset_mm=4.0)])
def test_outline_areas_in_closed_form(hinge):
    depth = (T - hinge.thickness_mm) / 2
    r = min(hinge.fillet_radius_mm, depth) if depth > 0 else 0.0
    notch = 0.0 if depth <= 0 else depth * (hinge.length_mm + 2 * r) - (2 - math.pi / 2) * r**2
    assert hinge.notch_area(T) == pytest.approx(notch, abs=1e-12)
    wall = hinge.wall_outline(T, 30.0)
    end = hinge.end_outline(T, 10.0)
    assert wall.area == pytest.approx(T * 30.0 - 4 * notch, rel=1e-12)
    assert end.area == pytest.approx(T * 10.0 - 2 * notch, rel=1e-12)
    # Green's theorem over the arcs agrees with a finely split polygon
    assert polygon_area(wall.points(math.pi / 4000)) == pytest.approx(wall.area, rel=1e-6)
    # and with the thickness profile (trapezoids of 5e-5 mm across the notches' steps)
    x = np.linspace(0.0, 10.0, 200_001)
    assert np.trapezoid(hinge.thickness_at(T, x), x) == pytest.approx(end.area, abs=2e-4)


def test_outline_is_a_closed_counter_clockwise_loop_with_named_boundaries():
    outline = Hinge().wall_outline(T, 20.0)
    curves = outline.curves
    for a, b in zip(curves, curves[1:] + curves[:1], strict=True):
        assert a.end == pytest.approx(b.start, abs=1e-12)
    assert outline.area > 0
    assert set(outline.names) == {"node_start", "node_end", "hub_top", "hub_bottom",
                                  "neck_top", "neck_bottom", "face_top", "face_bottom"}
    # the neck is t_h thick over L_h, offset + r_f from the node, at both ends
    neck = [c for c in outline.curves_named("neck_top") if c.start[1] == c.end[1]]
    h = Hinge()
    xs = sorted(min(c.start[0], c.end[0]) for c in neck)
    assert xs == pytest.approx([h.offset_mm + 0.5, 20.0 - h.offset_mm - 0.5 - 3.0])
    assert all(c.start[1] == pytest.approx(0.3) for c in neck)


def test_placing_and_mirroring_keep_the_shape():
    outline = Hinge().end_outline(T, 8.0)
    placed = outline.placed((3.0, -2.0), (3.0 + 1.0, -2.0 + 2.0))
    assert placed.area == pytest.approx(outline.area, rel=1e-12)
    mirrored = outline.mapped(np.diag([-1.0, 1.0]), (5.0, 0.0))
    assert mirrored.area == pytest.approx(outline.area, rel=1e-12)  # still counter-clockwise
    # placed on a wall end: the neck's centre where the ring puts it
    ring = Ring()
    b = ring.radial_bond(3)
    end = ring.hinge_outline(b, 1)
    i, j = ring.bonds[b]
    d = (ring.nodes[i] - ring.nodes[j]) / ring.bond_lengths[b]
    centre = ring.nodes[j] + ring.hinge.neck_centre(T) * d
    n = np.array([-d[1], d[0]])
    assert end.distance(centre + 0.3 * n) == pytest.approx(0.0, abs=1e-12)
    assert end.distance(centre)[0] == pytest.approx(0.3)


def test_outline_distance_to_lines_and_arcs():
    h = Hinge()
    outline = h.end_outline(T, 10.0)
    s0, r = h.offset_mm, h.fillet(T)
    # on the first fillet (centre (s0 + r, 0.3 + r)), half way round, and 0.1 mm inside
    c = np.array([s0 + r, 0.3 + r])
    on = c + r * np.array([-math.sqrt(0.5), -math.sqrt(0.5)])
    assert outline.distance(on)[0] == pytest.approx(0.0, abs=1e-12)
    assert outline.distance(c)[0] == pytest.approx(r)
    assert outline.distance([[5.0, 0.0]])[0] == pytest.approx(0.3)


def test_bad_hinges_raise():
    with pytest.raises(GeometryError, match="hinge fillet radius"):
        Hinge(fillet_radius_mm=-1.0)
    with pytest.raises(GeometryError, match="too short for a hinge at each end"):
        Hinge().wall_outline(T, 12.0)
    with pytest.raises(GeometryError, match="hinge_offset 1 mm puts a notch inside the hub"):
        Ring(hinge_offset=1.0)
    with pytest.raises(GeometryError, match="hinge_fillet_radius"):
        Ring(hinge_fillet_radius=float("nan"))
    with pytest.raises(GeometryError, match="too long to draw"):
        Ring(hinge_length=8.0).check_hinges_fit()
    Ring().check_hinges_fit()
    assert Ring(hinge_offset=3.0).hinge.offset_mm == 3.0


def test_beam_stiffness_of_the_notch():
    e, height = 3500.0, 10.0
    sharp = replace(Hinge(), fillet_radius_mm=0.0)
    assert sharp.beam_stiffness(T, e, height) == pytest.approx(e * height * 0.6**3 / 36.0)
    # fillets add compliance; a bigger fillet more
    values = [replace(Hinge(), fillet_radius_mm=r).beam_stiffness(T, e, height)
              for r in (0.0, 0.25, 0.5)]
    assert values[0] > values[1] > values[2]
