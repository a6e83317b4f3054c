"""Property tests: any parameters give a valid ring or the project's error, never NaN."""

import math

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from multiscale import GeometryError, Ring

lengths = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(min_value=1e-3, max_value=1e4),
)


def _check_valid(ring: Ring):
    assert ring.n_nodes == ring.n_cells * (1 + ring.outer_segments)
    assert ring.n_bonds == ring.n_cells * (2 + ring.outer_segments)
    assert np.all(np.isfinite(ring.nodes))
    assert ring.zero_modes - ring.states_of_self_stress == 2 * ring.n_nodes - ring.n_bonds
    assert ring.states_of_self_stress >= 0
    free = ring.cell_free_area
    assert math.isfinite(free) and 0.0 < free < ring.cell.centerline.area
    d = ring.largest_disk_diameter
    assert math.isfinite(d) and 0.0 < d
    assert ring.cell.free_region.contains(ring.cell.free_region.centroid).all()


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    n_cells=st.one_of(st.integers(-5, 48), st.floats(allow_nan=True)),
    outer_segments=st.integers(-1, 6),
    inner_radius=lengths,
    outer_radius=lengths,
    wall_thickness=lengths,
    hinge_thickness=lengths,
    hinge_length=lengths,
)
def test_any_input_gives_a_valid_ring_or_a_geometry_error(n_cells, outer_segments, inner_radius,
                                                          outer_radius, wall_thickness,
                                                          hinge_thickness, hinge_length):
    try:
        ring = Ring(n_cells=n_cells, outer_segments=outer_segments, inner_radius=inner_radius,
                    outer_radius=outer_radius, wall_thickness=wall_thickness,
                    hinge_thickness=hinge_thickness, hinge_length=hinge_length)
    except GeometryError as exc:
        assert str(exc)
        return
    _check_valid(ring)


@st.composite
def valid_rings(draw):
    n = draw(st.integers(3, 40))
    m = draw(st.integers(1, 5))
    r_in = draw(st.floats(10.0, 1000.0))
    r_out = r_in * draw(st.floats(1.2, 3.0))
    width = min(r_out - r_in, r_in * 2 * math.sin(math.pi / n))  # rough cell size
    t = width * draw(st.floats(0.001, 0.1))
    shortest = min(2 * r_in * math.sin(math.pi / n), 2 * r_out * math.sin(math.pi / (n * m)),
                   r_out - r_in)
    return dict(n_cells=n, outer_segments=m, inner_radius=r_in, outer_radius=r_out,
                wall_thickness=t, hinge_thickness=t * draw(st.floats(0.1, 1.0)),
                hinge_length=shortest * draw(st.floats(0.01, 0.45)))


@settings(max_examples=100, deadline=None)
@given(valid_rings())
def test_valid_parameters_always_build(params):
    _check_valid(Ring(**params))
