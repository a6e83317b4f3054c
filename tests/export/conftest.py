"""A small ring (4 cells) exported once per session, in both layouts."""

import numpy as np
import pytest

from multiscale.dem.packing import Packing, packing_from_spec, write_packings
from multiscale.export import DiskFill, export_printable
from multiscale.geometry import Ring

CLEARANCE = 0.3


@pytest.fixture(scope="session")
def small_ring():
    return Ring(n_cells=4)


@pytest.fixture(scope="session")
def packing_file(tmp_path_factory, small_ring):
    """A packings.json with the largest single disk at the cell's inscribed centre."""
    cell = small_ring.cell
    centre, radius = cell.free_region.inscribed_circle()
    packing = Packing(positions_mm=[centre], radii_mm=[radius], phi=cell.packing_fraction(
        2 * radius), cell_vertices_mm=cell.centerline.vertices,
        wall_thickness_mm=small_ring.wall_thickness)
    path = tmp_path_factory.mktemp("packings") / "packings.json"
    write_packings(path, [packing])
    return path


@pytest.fixture(scope="session")
def fill(small_ring, packing_file):
    return DiskFill.from_packing(small_ring, packing_from_spec(f"{packing_file}:0"), CLEARANCE)


@pytest.fixture(scope="session")
def assembled(tmp_path_factory, small_ring, fill):
    out = tmp_path_factory.mktemp("assembled")
    return export_printable(small_ring, out, fill, layout="assembled")


@pytest.fixture(scope="session")
def plate(tmp_path_factory, small_ring, fill):
    out = tmp_path_factory.mktemp("plate")
    return export_printable(small_ring, out, fill, layout="plate", formats=("stl", "3mf"))


def file_of(result, name):
    matches = [f for f in result.files if f.path.name == name]
    assert matches, f"{name} not written; got {[f.path.name for f in result.files]}"
    return matches[0]


def in_ring_frame(result, part, vertices):
    """Vertices (V, 3) of a part's file, placed on the bed, moved back to the ring's frame."""
    inverse = np.linalg.inv(result.placements[part])
    return vertices @ inverse[:3, :3].T + inverse[:3, 3]


def section_points(vertices, faces, origin, normal, z):
    """Points where the plane (origin, normal) cuts the mesh's edges at height z.

    The section of a prism by a vertical plane is a set of vertical segments and
    horizontal ones; the points where the section's segments cross height ``z``.
    """
    import trimesh

    mesh = trimesh.Trimesh(vertices, faces, process=False)
    segments = trimesh.intersections.mesh_plane(mesh, normal, origin)
    a, b = segments[:, 0], segments[:, 1]
    crossing = (a[:, 2] - z) * (b[:, 2] - z) <= 0.0
    a, b = a[crossing], b[crossing]
    dz = b[:, 2] - a[:, 2]
    t = np.divide(z - a[:, 2], dz, out=np.zeros_like(dz), where=np.abs(dz) > 1e-12)
    return a + t[:, None] * (b - a)
