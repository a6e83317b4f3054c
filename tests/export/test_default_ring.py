"""The paper's 16-cell ring, exported whole (slow: about a minute on 2 cores)."""

import pytest

from multiscale.export import DiskFill, HingeLayout, assert_printable, export_printable, read_stl
from multiscale.export.printable import JointSpec
from multiscale.geometry import Ring


@pytest.mark.slow
def test_default_ring_plate_export(tmp_path):
    ring = Ring()
    result = export_printable(ring, tmp_path, DiskFill.single(ring, 44.0), layout="plate")
    assert not result.ring_fits_bed and [c for _, c in result.arcs] == [6, 5, 5]
    layout, joint = HingeLayout(ring), JointSpec.of(ring)
    for f in result.files:
        if f.path.suffix != ".stl":
            continue
        if f.part == "walls":
            expected = layout.wall_volume
        elif f.part.startswith("arc_"):
            count = result.arcs[int(f.part.split("_")[1]) - 1][1]
            expected = (count / ring.n_cells * layout.wall_volume
                        + 2 * (joint.pin_volume - joint.socket_volume))
        else:
            expected = 3.14159265358979 * 43.7**2 / 4 * ring.height
        assert_printable(*read_stl(f.path), expected, rtol=0.01, name=f.part)
        if f.part != "walls":
            assert f.bbox_max[0] <= 250 and f.bbox_max[1] <= 210 and min(f.bbox_min) >= 0
