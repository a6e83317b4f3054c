"""The exported solids: closed, manifold, outward, right volumes; hinges and clearances in them."""

import math

import gmsh
import numpy as np
import pytest

from multiscale.export import HingeLayout, _occ, assert_printable, read_stl
from multiscale.export.printable import JointSpec

from .conftest import CLEARANCE, file_of, in_ring_frame, section_points


def test_every_stl_is_a_closed_outward_solid_of_the_right_volume(assembled, small_ring, fill):
    layout = HingeLayout(small_ring)
    joint = JointSpec.of(small_ring)
    h = small_ring.height
    d = fill.printed_diameters_mm[0]
    expected = {"walls.stl": layout.wall_volume,
                "disk.stl": math.pi * d * d / 4 * h}
    for k, (_, count) in enumerate(assembled.arcs):
        expected[f"arc_{k + 1}.stl"] = (count / small_ring.n_cells * layout.wall_volume
                                        + 2 * (joint.pin_volume - joint.socket_volume))
    assert len(assembled.arcs) == 4  # 300 mm ring on a 250 x 210 bed: arcs of one cell
    for name, volume in expected.items():
        vertices, faces = read_stl(file_of(assembled, name).path)
        check = assert_printable(vertices, faces, volume, rtol=0.01, name=name)
        assert abs(check.volume_error) < 1e-3, (name, check.volume_error)


def test_step_files_reimport_with_the_same_volume(assembled, small_ring):
    layout = HingeLayout(small_ring)
    volume = _occ.step_volume(file_of(assembled, "walls.step").path)
    assert volume == pytest.approx(layout.wall_volume, rel=1e-6)
    for f in assembled.files:
        if f.path.suffix == ".step":
            assert _occ.step_volume(f.path) == pytest.approx(f.volume_mm3, rel=1e-6)


def test_a_section_through_a_joint_shows_the_neck(assembled, small_ring):
    vertices, faces = read_stl(file_of(assembled, "walls.stl").path)
    vertices = in_ring_frame(assembled, "walls", vertices)
    layout = HingeLayout(small_ring)
    h = small_ring.height
    for bond, _end, x, y in layout.neck_centres()[::7]:
        i, j = small_ring.bonds[int(bond)]
        along = small_ring.nodes[j] - small_ring.nodes[i]
        along /= np.linalg.norm(along)
        across = np.array([-along[1], along[0]])
        centre = np.array([x, y, h / 2])
        points = section_points(vertices, faces, centre, [*along, 0.0], h / 2)
        offsets = (points[:, :2] - centre[:2]) @ across
        near = offsets[np.abs(offsets) < 2 * small_ring.wall_thickness]
        assert near.max() - near.min() == pytest.approx(small_ring.hinge_thickness, abs=1e-4)
        # halfway along the wall the section is the full wall thickness
        middle = np.array([*(small_ring.nodes[i] + small_ring.nodes[j]) / 2, h / 2])
        points = section_points(vertices, faces, middle, [*along, 0.0], h / 2)
        offsets = (points[:, :2] - middle[:2]) @ across
        near = offsets[np.abs(offsets) < 2 * small_ring.wall_thickness]
        assert near.max() - near.min() == pytest.approx(small_ring.wall_thickness, abs=1e-4)


def test_disks_are_printed_smaller_by_the_clearance(assembled, small_ring, fill):
    vertices, faces = read_stl(file_of(assembled, "disk.stl").path)
    largest = small_ring.largest_disk_diameter
    width = vertices[:, 0].max() - vertices[:, 0].min()
    assert width == pytest.approx(largest - CLEARANCE, abs=0.02)
    # assembled: the disk's gap to the inner wall's face is half the clearance
    walls_v, walls_f = read_stl(file_of(assembled, "walls.stl").path)
    walls_v = in_ring_frame(assembled, "walls", walls_v)
    centre = fill.centres_in_ring(small_ring)[0, 0]
    k = small_ring.inner_bond(0)
    p, q = small_ring.nodes[small_ring.bonds[k]]
    chord = (q - p) / np.linalg.norm(q - p)
    inward = np.array([-chord[1], chord[0]])  # cell 0 lies to the left of the inner chord
    h = small_ring.height
    points = section_points(walls_v, walls_f, [*centre, h / 2], [*chord, 0.0], h / 2)
    along = (points[:, :2] - centre) @ inward
    face = along[along < 0].max()  # nearest wall face towards the cavity
    disk_edge = -(largest - CLEARANCE) / 2
    assert disk_edge - face == pytest.approx(CLEARANCE / 2, abs=0.02)


def _to_ring(dim_tags, placement):
    """Apply the inverse of a part's bed placement to imported OCC shapes."""
    inverse = np.linalg.inv(placement)
    gmsh.model.occ.affineTransform(dim_tags, inverse[:3, :].ravel().tolist())


@pytest.mark.parametrize("which", ["assembled", "plate"])
def test_every_part_file_is_placed_on_the_bed(which, assembled, plate, small_ring):
    """STL and STEP as printed, in both layouts: on z = 0, centred, inside the bed when
    the part fits (the whole 4-cell ring, 300 mm across, does not)."""
    result = {"assembled": assembled, "plate": plate}[which]
    bed = result.bed
    parts = [f for f in result.files if f.path.suffix in (".stl", ".step")]
    assert {f.part for f in parts} == {"walls", "disk", *(f"arc_{k + 1}" for k in
                                                           range(len(result.arcs)))}
    for f in parts:
        assert f.bbox_min[2] == pytest.approx(0.0, abs=1e-6), f
        assert f.bbox_max[2] == pytest.approx(small_ring.height, abs=1e-6), f
        centre = [(a + b) / 2 for a, b in zip(f.bbox_min, f.bbox_max, strict=True)]
        if f.part.startswith("arc_") or f.part == "disk":
            # arcs: their outline's hull is centred, the mesh's box within the margins
            assert f.fits_bed, f
            assert f.bbox_min[0] >= bed.margin_mm - 1e-6 and f.bbox_min[1] >= 0, f
            assert f.bbox_max[0] <= bed.width_mm and f.bbox_max[1] <= bed.depth_mm, f
        else:
            assert not f.fits_bed and max(f.size[:2]) > bed.width_mm, f
            assert centre[:2] == pytest.approx([bed.width_mm / 2, bed.depth_mm / 2], abs=0.5)
    for f in parts:
        if f.part == "disk":
            assert [(a + b) / 2 for a, b in zip(f.bbox_min[:2], f.bbox_max[:2], strict=True)] \
                == pytest.approx([bed.width_mm / 2, bed.depth_mm / 2], abs=1e-6)


def test_assembled_3mf_puts_the_parts_back_in_the_ring(assembled, small_ring):
    import trimesh

    scene = trimesh.load(file_of(assembled, "assembled.3mf").path, force="scene")
    walls = scene.dump(concatenate=False)
    boxes = {m.metadata.get("name", ""): m.bounds for m in walls}
    lo, hi = np.min([b[0] for b in boxes.values()], axis=0), np.max(
        [b[1] for b in boxes.values()], axis=0)
    radius = small_ring.outer_radius + small_ring.wall_thickness / 2
    assert lo[:2] == pytest.approx([-radius, -radius], abs=0.5)
    assert hi[:2] == pytest.approx([radius, radius], abs=0.5)


def test_arcs_fit_the_bed_and_assemble(assembled, plate, small_ring):
    bed = plate.bed
    for f in plate.files:
        if f.path.name.startswith("arc_") or f.path.name.startswith("plate_"):
            assert f.bbox_min[0] >= 0 and f.bbox_min[1] >= 0, f
            assert f.bbox_max[0] <= bed.width_mm and f.bbox_max[1] <= bed.depth_mm, f
            assert f.bbox_min[2] == pytest.approx(0.0, abs=1e-6)
    # in the ring's frame neighbouring arcs touch but do not overlap (pins go in sockets)
    paths = [file_of(assembled, f"arc_{k}.step").path for k in (1, 2)]
    with _occ.occ_model("assemble"), _occ._quiet_stdout():
        a = gmsh.model.occ.importShapes(str(paths[0]))
        b = gmsh.model.occ.importShapes(str(paths[1]))
        _to_ring(a, assembled.placements["arc_1"])
        _to_ring(b, assembled.placements["arc_2"])
        gmsh.model.occ.synchronize()
        va, vb = (sum(gmsh.model.occ.getMass(3, t) for _, t in s) for s in (a, b))
        common, _ = gmsh.model.occ.intersect(a, b)
        gmsh.model.occ.synchronize()
        overlap = sum(gmsh.model.occ.getMass(3, t) for d, t in common if d == 3)
        a = gmsh.model.occ.importShapes(str(paths[0]))
        b = gmsh.model.occ.importShapes(str(paths[1]))
        _to_ring(a, assembled.placements["arc_1"])
        _to_ring(b, assembled.placements["arc_2"])
        union, _ = gmsh.model.occ.fuse(a, b)
        gmsh.model.occ.synchronize()
        solids = [t for d, t in union if d == 3]
    assert overlap < 1e-6 * (va + vb)
    assert len(solids) == 1  # the two arcs meet over the lap faces


def test_3mf_has_one_object_per_part(assembled, plate, small_ring):
    import trimesh

    scene = trimesh.load(file_of(assembled, "assembled.3mf").path, force="scene")
    assert set(scene.geometry) == {"walls", "disk"}
    assert len(scene.graph.nodes_geometry) == 1 + small_ring.n_cells
    total = sum(f.objects for f in plate.files if f.path.suffix == ".3mf")
    assert total == len(plate.arcs) + small_ring.n_cells
    for f in plate.files:
        if f.path.suffix == ".3mf":
            loaded = trimesh.load(f.path, force="scene")
            for name, mesh in loaded.geometry.items():
                assert mesh.is_watertight and mesh.is_winding_consistent, name
                assert mesh.volume > 0
