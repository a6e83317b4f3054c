"""Bad input gives one clear error (and exit status 2 on the command line)."""

import numpy as np
import pytest

from multiscale.cli import main
from multiscale.dem.packing import Packing, write_packings
from multiscale.errors import ConfigError, GeometryError, ParameterError
from multiscale.export import Bed, DiskFill, export_printable, split_into_arcs
from multiscale.export.hinges import HingeLayout
from multiscale.geometry import Ring


@pytest.fixture
def ring():
    return Ring(n_cells=4)


def _packing(ring, positions, radii, vertices=None):
    cell = ring.cell
    return Packing(positions_mm=positions, radii_mm=radii, phi=0.5,
                   cell_vertices_mm=cell.centerline.vertices if vertices is None else vertices,
                   wall_thickness_mm=ring.wall_thickness)


def test_clearance_larger_than_the_disk(ring):
    with pytest.raises(ParameterError, match="clearance 50 mm is not smaller than the disk"):
        DiskFill.single(ring, 40.0, clearance_mm=50.0)
    with pytest.raises(ParameterError, match="clearance"):
        DiskFill.single(ring, 40.0, clearance_mm=-0.1)


def test_disk_that_cannot_fit_a_cell(ring):
    largest = ring.largest_disk_diameter
    DiskFill.single(ring, largest + 0.3, clearance_mm=0.3)  # fits once shrunk
    with pytest.raises(GeometryError, match="does not fit a cell"):
        DiskFill.single(ring, largest + 0.5, clearance_mm=0.3)


def test_packing_disks_outside_the_free_region_or_overlapping(ring):
    centre, radius = ring.cell.free_region.inscribed_circle()
    with pytest.raises(GeometryError, match="leaves the cell's free region"):
        DiskFill.from_packing(ring, _packing(ring, [centre], [radius + 1.0]))
    small = radius / 3
    pair = [centre - [small / 2, 0], centre + [small / 2, 0]]
    with pytest.raises(GeometryError, match="overlap"):
        DiskFill.from_packing(ring, _packing(ring, pair, [small, small]))
    ok = DiskFill.from_packing(ring, _packing(ring, [centre - [small, 0], centre + [small, 0]],
                                              [small, small]))
    assert ok.n_disks == 2 and ok.part_names() == ["disk", "disk"]
    mixed = DiskFill.from_packing(ring, _packing(
        ring, [centre - [small, 0], centre + [small, 0]], [small, small / 2]))
    assert mixed.part_names()[0] != mixed.part_names()[1]


def test_packing_of_another_cell(ring):
    centre, radius = ring.cell.free_region.inscribed_circle()
    other = Ring(n_cells=5).cell.centerline.vertices
    with pytest.raises(ConfigError, match="made for another cell"):
        DiskFill.from_packing(ring, _packing(ring, [centre], [radius / 2], vertices=other))


def test_hinge_thicker_than_the_wall():
    with pytest.raises(GeometryError, match="thicker than the wall"):
        Ring(hinge_thickness=3.0)


def test_bed_smaller_than_one_cell(ring):
    with pytest.raises(ParameterError, match="smaller than one cell"):
        split_into_arcs(HingeLayout(ring), Bed(60.0, 40.0))
    with pytest.raises(ParameterError, match="WxH"):
        Bed.parse("big")
    assert Bed.parse("250x210") == Bed()


def test_unknown_format_or_layout(ring, tmp_path):
    with pytest.raises(ParameterError, match="unknown format"):
        export_printable(ring, tmp_path, formats=["obj"])
    with pytest.raises(ParameterError, match="unknown layout"):
        export_printable(ring, tmp_path, layout="exploded")


@pytest.mark.parametrize("args, match", [
    (["--disk-diameter", "30", "--clearance", "31"], "clearance 31 mm is not smaller"),
    (["--disk-diameter", "80"], "does not fit a cell"),
    (["--bed", "50x40"], "smaller than one cell"),
    (["--bed", "huge"], "WxH"),
    (["--formats", "stl,obj"], "unknown format"),
    (["--fill", "nope/packings.json:0"], "does not exist"),
])
def test_cli_bad_input_one_line_exit_2(tmp_path, capsys, args, match):
    cfg = tmp_path / "ring.toml"
    cfg.write_text("n_cells = 4\n")
    assert main(["export", "--config", str(cfg), *args, "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("multiscale: error:") and match in err


def test_cli_hinge_thicker_than_wall(tmp_path, capsys):
    cfg = tmp_path / "ring.toml"
    cfg.write_text("n_cells = 4\nhinge_thickness = 2.5\n")
    assert main(["export", "--config", str(cfg), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "thicker than the wall" in err


def test_cli_packing_index_out_of_range(tmp_path, capsys):
    ring = Ring(n_cells=4)
    centre, radius = ring.cell.free_region.inscribed_circle()
    path = tmp_path / "packings.json"
    write_packings(path, [_packing(ring, [centre], [radius])])
    cfg = tmp_path / "ring.toml"
    cfg.write_text("n_cells = 4\n")
    assert main(["export", "--config", str(cfg), "--fill", f"{path}:3",
                 "--out", str(tmp_path / "o")]) == 2
    assert "packing 3 does not exist" in capsys.readouterr().err
    assert np.isfinite(radius)
