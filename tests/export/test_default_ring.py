"""The paper's 16-cell ring, exported whole (slow: about a minute on 2 cores)."""

import shutil
import subprocess

import pytest

from multiscale.export import DiskFill, HingeLayout, assert_printable, export_printable, read_stl
from multiscale.export.printable import JointSpec
from multiscale.geometry import Ring


@pytest.mark.slow
def test_default_ring_export_as_written_slices(tmp_path):
    """Issue 9 item 7: with the default (assembled) layout, arc_1.stl was 255 x 150.6 mm
    and arc_2.stl 111 x 244 mm as written, refused on the 250 x 210 mm bed."""
    ring = Ring()
    result = export_printable(ring, tmp_path, DiskFill.single(ring, 44.0), formats=("stl",))
    assert not result.ring_fits_bed and [c for _, c in result.arcs] == [6, 5, 5]
    layout, joint = HingeLayout(ring), JointSpec.of(ring)
    prusa = shutil.which("prusa-slicer")
    for f in result.files:
        if f.part == "walls":
            expected = layout.wall_volume
        elif f.part.startswith("arc_"):
            count = result.arcs[int(f.part.split("_")[1]) - 1][1]
            expected = (count / ring.n_cells * layout.wall_volume
                        + 2 * (joint.pin_volume - joint.socket_volume))
        else:
            expected = 3.14159265358979 * 43.7**2 / 4 * ring.height
        assert_printable(*read_stl(f.path), expected, rtol=0.01, name=f.part)
        if f.part == "walls":
            assert not f.fits_bed
            continue
        assert f.fits_bed and f.bbox_max[0] <= 250 and f.bbox_max[1] <= 210
        assert min(f.bbox_min) >= -1e-6
        if prusa:
            run = subprocess.run([prusa, "--export-gcode", "--fill-density", "20%",
                                  "--bed-shape", "0x0,250x0,250x210,0x210", "--output",
                                  str(tmp_path / f"{f.part}.gcode"), str(f.path)],
                                 capture_output=True, text=True, timeout=600)
            assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
