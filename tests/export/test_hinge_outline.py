"""The FEM's hinge is the printed hinge (issue 9 item 4): the meshed hinge of
:func:`multiscale.fem.meshing.hinge`, which gives k_theta, and the section of the
printed walls (``walls.stl``) at every kind of wall end are the same outline: the same
area and the same boundary points, to the chords' sagitta of the two meshes."""

import numpy as np
import pytest

from multiscale.export import read_stl
from multiscale.fem import meshing

from .conftest import file_of, in_ring_frame


def _horizontal_section(vertices, faces, z):
    """Segments (S, 2, 2) where the plane at height z cuts the triangles."""
    tri = vertices[faces]
    out = []
    for first, second in ((0, 1), (1, 2), (2, 0)):
        a, b = tri[:, first], tri[:, second]
        t = (z - a[:, 2]) / np.where(b[:, 2] != a[:, 2], b[:, 2] - a[:, 2], np.inf)
        hit = (t > 0.0) & (t < 1.0)
        out.append(np.where(hit[:, None], a[:, :2] + t[:, None] * (b[:, :2] - a[:, :2]), np.nan))
    points = np.stack(out, axis=1)  # (F, 3, 2), NaN where an edge is not cut
    cut = np.sum(~np.isnan(points[:, :, 0]), axis=1) == 2
    return np.array([p[~np.isnan(p[:, 0])] for p in points[cut]])


def _local(points, ring, bond, end):
    """Points (..., 2) of the ring's frame in the wall-local frame of a wall end."""
    i, j = ring.bonds[bond] if end == 0 else ring.bonds[bond][::-1]
    d = (ring.nodes[j] - ring.nodes[i]) / ring.bond_lengths[bond]
    n = np.array([-d[1], d[0]])
    rel = points - ring.nodes[i]
    return np.stack([rel @ d, rel @ n], axis=-1)


def _clipped(segments, lo, hi):
    """Segments cut to lo <= x <= hi (the window's ends cross only the straight faces)."""
    out = []
    for (x0, y0), (x1, y1) in segments:
        if max(x0, x1) < lo or min(x0, x1) > hi:
            continue
        if x0 != x1:
            t = np.clip((np.array([lo, hi]) - x0) / (x1 - x0), 0.0, 1.0)
            (a, b) = sorted(t)
            x0, y0, x1, y1 = (x0 + a * (x1 - x0), y0 + a * (y1 - y0),
                              x0 + b * (x1 - x0), y0 + b * (y1 - y0))
        out.append(((x0, y0), (x1, y1)))
    return np.array(out)


def _area(segments):
    """Area of a wall (a graph over x on each face, y > 0 and y < 0) from its boundary."""
    (x0, y0), (x1, y1) = segments[:, 0].T, segments[:, 1].T
    return float(np.sum(np.abs(0.5 * (y0 + y1)) * np.abs(x1 - x0)))


def _distance(points, segments):
    a, b = segments[:, 0], segments[:, 1]
    d = b - a
    u = np.clip(np.einsum("pk,sk->ps", points, d) - np.einsum("sk,sk->s", a, d),
                0.0, None) / np.maximum(np.einsum("sk,sk->s", d, d), 1e-300)
    u = np.clip(u, 0.0, 1.0)
    nearest = a[None] + u[..., None] * d[None]
    return np.linalg.norm(points[:, None] - nearest, axis=2).min(axis=1)


@pytest.fixture(scope="module")
def fem_hinge(small_ring, tmp_path_factory):
    return meshing.hinge(small_ring.wall_thickness, small_ring.hinge,
                         mesh_dir=tmp_path_factory.mktemp("meshes"))


def test_the_meshed_hinge_is_the_printed_hinge(assembled, small_ring, fem_hinge):
    ring, hinge, t = small_ring, small_ring.hinge, small_ring.wall_thickness
    vertices, faces = read_stl(file_of(assembled, "walls.stl").path)
    printed = _horizontal_section(in_ring_frame(assembled, "walls", vertices), faces,
                                  ring.height / 2)
    # the FEM mesh in the wall-local frame: its node (clamp) at x = 0
    mesh = fem_hinge.mesh
    facets = mesh.facets[:, mesh.boundary_facets()]
    fem_points = fem_hinge.points + [hinge.neck_centre(t), 0.0]
    fem_segments = fem_points[facets.T]
    lo, hi = hinge.offset_mm - 0.25 * t, hinge.notch_end(t) + 1.0  # the wall alone there
    exact = t * (hi - lo) - 2.0 * hinge.notch_area(t)
    fem = _clipped(fem_segments, lo, hi)
    fem_area = _area(fem)
    assert fem_area == pytest.approx(exact, rel=2e-3)  # chords of 0.1 mm on the fillets
    assert fem_area > exact  # concave fillets: the chords add material
    ends = [(ring.inner_bond(0), 0), (ring.inner_bond(0), 1), (ring.radial_bond(1), 0),
            (ring.radial_bond(1), 1), (ring.outer_bond(1), 0), (ring.outer_bond(2), 1)]
    for bond, end in ends:
        local = _local(printed, ring, bond, end)
        # this wall's boundary: within t/2 of its centre-line (past the hub no other wall
        # comes that close), over the window
        near = local[(np.abs(local[:, :, 1]) < t / 2 + 1e-3).all(axis=1)  # STL: float32
                     & (local[:, :, 0].max(axis=1) > lo) & (local[:, :, 0].min(axis=1) < hi)]
        section = _clipped(near, lo, hi)
        # the same area as the meshed hinge and the outline's closed form: both meshes
        # split the 0.5 mm fillets into chords of about 0.1 mm (the print's smallest
        # element), whose sagitta c^2 / 8 r = 2.5e-3 mm adds ~1.3e-3 mm2 per fillet
        assert _area(section) == pytest.approx(exact, rel=2e-3), (bond, end)
        assert _area(section) == pytest.approx(fem_area, rel=2e-3), (bond, end)
        # every FEM boundary node lies on the printed section and every printed vertex on
        # the FEM's boundary, to that sagitta (a sharp neck would be 0.1 mm off)
        boundary = fem_points[np.unique(facets)]
        inside = boundary[(boundary[:, 0] > lo) & (boundary[:, 0] < hi)]
        assert _distance(inside, section).max() < 3e-3, (bond, end)
        assert _distance(section.reshape(-1, 2), fem).max() < 3e-3, (bond, end)
    # and the neck is where the print has it: t_h thick, offset + r_f from the node
    neck = fem_points[fem_hinge.nodes("neck_top")]
    assert neck[:, 1].min() == pytest.approx(hinge.thickness_mm / 2, abs=1e-9)
    assert neck[:, 0].min() == pytest.approx(hinge.offset_mm, abs=1e-9)
