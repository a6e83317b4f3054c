"""gmsh recipes: named groups, contact refinement, the cache, reference meshes, the
printed hinge's outline."""

import os
from dataclasses import replace

import numpy as np
import pytest

from multiscale import GeometryError, Ring
from multiscale.fem import meshing
from multiscale.geometry import Hinge, default_hinge


def _area(fem_mesh):
    p, t = fem_mesh.mesh.p, fem_mesh.mesh.t
    return 0.5 * np.abs((p[0, t[1]] - p[0, t[0]]) * (p[1, t[2]] - p[1, t[0]])
                        - (p[0, t[2]] - p[0, t[0]]) * (p[1, t[1]] - p[1, t[0]])).sum()


def _boundary_nodes(fem_mesh):
    return fem_mesh.points[np.unique(fem_mesh.mesh.facets[:, fem_mesh.mesh.boundary_facets()])]


def test_quarter_disk_groups_and_refinement(tmp_path):
    fem_mesh = meshing.disk_quarter(20.0, contact_size_mm=0.005, mesh_dir=tmp_path)
    assert {"surface", "sym_x", "sym_y"} <= set(fem_mesh.mesh.boundaries)
    p = fem_mesh.points
    np.testing.assert_allclose(np.hypot(*p[fem_mesh.nodes("surface")].T), 10.0, atol=1e-9)
    edges = fem_mesh.edges("surface")
    lengths = np.linalg.norm(p[edges[:, 1]] - p[edges[:, 0]], axis=1)
    near = np.linalg.norm(p[edges].mean(axis=1) - [0.0, 10.0], axis=1) < 0.02
    assert lengths[near].max() < 0.0075  # the contact size, give or take gmsh
    assert lengths.max() > 0.3  # coarse away from the contact
    area = fem_mesh.mesh.volume() if hasattr(fem_mesh.mesh, "volume") else None
    del area


def test_cache_skips_gmsh(tmp_path, monkeypatch):
    first = meshing.disk_quarter(20.0, contact_size_mm=0.05, mesh_dir=tmp_path)
    assert first.path.parent == tmp_path / "cache"

    def no_gmsh(name):
        raise AssertionError("gmsh must not run for a cached mesh")

    monkeypatch.setattr(meshing, "_gmsh", no_gmsh)
    second = meshing.disk_quarter(20.0, contact_size_mm=0.05, mesh_dir=tmp_path)
    assert second.path == first.path
    np.testing.assert_array_equal(second.mesh.t, first.mesh.t)


def test_reference_meshes_load_without_gmsh(mesh_dir, monkeypatch):
    references = sorted((mesh_dir / "reference").glob("*.msh"))
    assert references, "reference meshes are committed under meshes/reference"
    monkeypatch.setattr(meshing, "_gmsh", lambda name: (_ for _ in ()).throw(AssertionError))
    fem_mesh = meshing.disk_quarter(20.0, contact_size_mm=float(np.sqrt(4 * 0.5 * 10 / (
        np.pi * 3500.0))) / 8.0, mesh_dir=mesh_dir)
    assert fem_mesh.path.parent.name == "reference"


@pytest.mark.parametrize("recipe, groups", [
    (lambda d: meshing.disk(20.0, mesh_dir=d), {"surface"}),
    (lambda d: meshing.disk_pair_half(20.0, mesh_dir=d),
     {"top_upper", "top_lower", "bottom_upper", "bottom_lower", "sym_x"}),
    (lambda d: meshing.disk_on_wall_half(20.0, mesh_dir=d),
     {"disk_upper", "disk_lower", "wall_face", "wall_back", "sym_x"}),
    (lambda d: meshing.wall_segment(mesh_dir=d),
     {"end_left", "end_right", "face_top", "face_bottom"}),
    (lambda d: meshing.hinge(mesh_dir=d), {"clamp", "end", "neck_top", "neck_bottom"}),
    (lambda d: meshing.rigid_plate(mesh_dir=d), {"face"}),
])
def test_every_recipe_names_its_boundaries(recipe, groups, mesh_dir):
    fem_mesh = recipe(mesh_dir)
    assert groups <= set(fem_mesh.mesh.boundaries)


def test_wall_segment_is_the_printed_wall(mesh_dir):
    """Every boundary node on the outline of Hinge.wall_outline; the area that of the
    outline, less the chords' sagitta on the fillets."""
    fem_mesh = meshing.wall_segment(mesh_dir=mesh_dir)
    hinge = default_hinge()
    outline = hinge.wall_outline(2.0, 20.0)
    assert outline.area == pytest.approx(40.0 - 4 * hinge.notch_area(2.0), rel=1e-12)
    assert outline.distance(_boundary_nodes(fem_mesh)).max() < 1e-9
    # chords of the mesh size (t_h/4 = 0.15 mm) on fillets of 0.5 mm: sagitta 6 um
    assert _area(fem_mesh) == pytest.approx(outline.area, rel=1e-3)
    assert _area(fem_mesh) > outline.area  # the fillets are concave: chords add material
    # the ends are at the nodes, full thickness; the necks t_h thick
    end = fem_mesh.points[fem_mesh.nodes("end_left")]
    assert np.ptp(end[:, 1]) == pytest.approx(2.0) and np.allclose(end[:, 0], 0.0)
    neck = fem_mesh.points[fem_mesh.nodes("neck_top")]
    assert neck[:, 1].min() == pytest.approx(0.3, abs=1e-12)


def test_hinge_mesh_is_the_printed_hinge(mesh_dir):
    fem_mesh = meshing.hinge(mesh_dir=mesh_dir)
    hinge = default_hinge()
    centre = hinge.neck_centre(2.0)
    outline = hinge.end_outline(2.0, hinge.notch_end(2.0) + 4.0).mapped(np.eye(2),
                                                                          (-centre, 0.0))
    assert outline.distance(_boundary_nodes(fem_mesh)).max() < 1e-9
    assert _area(fem_mesh) == pytest.approx(outline.area, rel=1e-3)
    clamp = fem_mesh.points[fem_mesh.nodes("clamp")]
    assert np.allclose(clamp[:, 0], -centre)  # the node, where the hub holds the wall
    # no stray nodes (the arcs' centre points are not in the mesh)
    assert np.unique(fem_mesh.mesh.t).size == fem_mesh.mesh.p.shape[1]


def test_hinge_parameters_key_the_cache(tmp_path):
    a = meshing.hinge(mesh_dir=tmp_path)
    other = replace(default_hinge(), fillet_radius_mm=0.3)
    b = meshing.hinge(hinge=other, mesh_dir=tmp_path)
    assert a.path != b.path
    length = other.notch_end(2.0) + 4.0
    assert _area(b) == pytest.approx(other.end_outline(2.0, length).area, rel=1e-3)


def test_mesh_cache_is_under_the_user_cache_dir(tmp_path, monkeypatch):
    monkeypatch.delenv("MULTISCALE_MESH_DIR", raising=False)
    monkeypatch.delenv("MULTISCALE_CACHE_DIR", raising=False)
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    monkeypatch.delenv("XDG_CACHE_HOME", raising=False)
    assert meshing.mesh_cache_dir() == tmp_path / "home" / ".cache" / "multiscale" / "meshes"
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert meshing.mesh_cache_dir() == tmp_path / "xdg" / "multiscale" / "meshes"
    monkeypatch.setenv("MULTISCALE_CACHE_DIR", str(tmp_path / "mine"))
    assert meshing.mesh_cache_dir() == tmp_path / "mine" / "meshes"
    work = tmp_path / "work"
    work.mkdir()
    monkeypatch.chdir(work)
    fem_mesh = meshing.rigid_plate(size_mm=2.0)
    assert fem_mesh.path.parent == tmp_path / "mine" / "meshes"
    assert list(work.iterdir()) == []  # nothing in the working directory
    assert oct(os.stat(fem_mesh.path).st_mode & 0o777) == "0o644"


def test_cell_with_disks_has_the_rings_hinges(tmp_path):
    ring = Ring()
    cell = ring.cell
    centre, radius = cell.free_region.inscribed_circle()
    fem_mesh = meshing.cell_with_disks(cell, [centre], [1.8 * radius], hinge=ring.hinge,
                                       mesh_dir=tmp_path)
    assert {"walls", "disk_0"} <= set(fem_mesh.mesh.subdomains)
    assert {"wall_surface", "disk_0_surface"} <= set(fem_mesh.mesh.boundaries)
    # the walls' boundary is made of the printed walls' outlines and the hub disks
    walls = fem_mesh.points[fem_mesh.nodes("wall_surface")]
    bonds = ring.cell_bonds[0]
    on_wall = np.min([ring.wall_outline(b).distance(walls) for b in bonds], axis=0)
    hubs = ring.nodes[list(ring.cell_nodes[0])]
    on_hub = np.min(np.abs(np.linalg.norm(walls[:, None] - hubs[None], axis=2)
                           - ring.wall_thickness / 2), axis=1)
    assert np.minimum(on_wall, on_hub).max() < 1e-6
    # a neck on both faces of every wall end: its corners are nodes of the mesh
    hinge, t = ring.hinge, ring.wall_thickness
    s0 = hinge.offset_mm + hinge.fillet(t)
    for b in bonds:
        for end in (0, 1):
            i, j = ring.bonds[b] if end == 0 else ring.bonds[b][::-1]
            d = (ring.nodes[j] - ring.nodes[i]) / ring.bond_lengths[b]
            n = np.array([-d[1], d[0]])
            for x in (s0, s0 + hinge.length_mm):
                for y in (hinge.thickness_mm / 2, -hinge.thickness_mm / 2):
                    corner = ring.nodes[i] + x * d + y * n
                    assert np.linalg.norm(walls - corner, axis=1).min() < 1e-6


def test_bad_geometry_raises():
    with pytest.raises(GeometryError, match="diameter"):
        meshing.disk_quarter(-1.0)
    with pytest.raises(GeometryError, match="thicker than the wall"):
        meshing.wall_segment(hinge=Hinge(thickness_mm=3.0))
    with pytest.raises(GeometryError, match="too short for a hinge at each end"):
        meshing.wall_segment(length_mm=8.0)
