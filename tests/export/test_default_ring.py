"""The paper's 16-cell ring, exported whole (slow: about a minute on 2 cores)."""

import shutil

import pytest

from multiscale.export import DiskFill, assert_printable, export_printable, read_stl
from multiscale.geometry import Ring
from tests.export._whole_ring import expected_volume_mm3, slice_mk3s


@pytest.mark.slow
def test_default_ring_export_as_written_slices(tmp_path):
    """Issue 9 item 7: with the default (assembled) layout, arc_1.stl was 255 x 150.6 mm
    and arc_2.stl 111 x 244 mm as written, refused on the 250 x 210 mm bed."""
    ring = Ring()
    result = export_printable(ring, tmp_path, DiskFill.single(ring, 44.0), formats=("stl",))
    assert not result.ring_fits_bed and [c for _, c in result.arcs] == [6, 5, 5]
    prusa = shutil.which("prusa-slicer")
    for f in result.files:
        expected = expected_volume_mm3(ring, result, f.part)
        assert_printable(*read_stl(f.path), expected, rtol=0.01, name=f.part)
        if f.part == "walls":
            assert not f.fits_bed
            continue
        assert f.fits_bed and f.bbox_max[0] <= 250 and f.bbox_max[1] <= 210
        assert min(f.bbox_min) >= -1e-6
        if prusa:
            slice_mk3s(prusa, f.path, tmp_path / f"{f.part}.gcode")
