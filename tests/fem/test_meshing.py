"""gmsh recipes: named groups, contact refinement, the cache, reference meshes."""

import numpy as np
import pytest

from multiscale import GeometryError, Ring
from multiscale.fem import meshing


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


def test_wall_segment_area(mesh_dir):
    fem_mesh = meshing.wall_segment(mesh_dir=mesh_dir)
    p, t = fem_mesh.mesh.p, fem_mesh.mesh.t
    area = 0.5 * np.abs((p[0, t[1]] - p[0, t[0]]) * (p[1, t[2]] - p[1, t[0]])
                        - (p[0, t[2]] - p[0, t[0]]) * (p[1, t[1]] - p[1, t[0]])).sum()
    assert area == pytest.approx(17.0 * 2.0 + 3.0 * 0.6, rel=1e-9)


def test_cell_with_disks(tmp_path):
    cell = Ring().cell
    centre, radius = cell.free_region.inscribed_circle()
    fem_mesh = meshing.cell_with_disks(cell, [centre], [1.8 * radius], mesh_dir=tmp_path)
    assert {"walls", "disk_0"} <= set(fem_mesh.mesh.subdomains)
    assert {"wall_surface", "disk_0_surface"} <= set(fem_mesh.mesh.boundaries)


def test_bad_geometry_raises():
    with pytest.raises(GeometryError, match="diameter"):
        meshing.disk_quarter(-1.0)
    with pytest.raises(GeometryError, match="hinge"):
        meshing.wall_segment(hinge_thickness_mm=3.0)
