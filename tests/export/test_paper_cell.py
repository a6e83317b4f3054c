"""The inferred paper's cell (studies/presets/paper_cell.toml) prints like the default ring
(slow: the whole ring is exported, about a minute on 2 cores)."""

import math
import shutil
import subprocess
from pathlib import Path

import pytest

from multiscale.config import ring_from_config
from multiscale.export import DiskFill, HingeLayout, assert_printable, export_printable, read_stl
from multiscale.export.printable import JointSpec

PRESET = Path(__file__).resolve().parents[2] / "studies" / "presets" / "paper_cell.toml"


@pytest.mark.slow
def test_the_fitted_ring_exports_and_slices(tmp_path):
    ring = ring_from_config(PRESET)
    result = export_printable(ring, tmp_path, DiskFill.single(ring, 44.0), formats=("stl",))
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
            expected = math.pi * 43.7**2 / 4 * ring.height
        assert_printable(*read_stl(f.path), expected, rtol=0.01, name=f.part)
        if not f.fits_bed:
            continue
        assert f.bbox_max[0] <= 250 and f.bbox_max[1] <= 210 and min(f.bbox_min) >= -1e-6
        if prusa:
            run = subprocess.run([prusa, "--export-gcode", "--fill-density", "20%",
                                  "--bed-shape", "0x0,250x0,250x210,0x210", "--output",
                                  str(tmp_path / f"{f.part}.gcode"), str(f.path)],
                                 capture_output=True, text=True, timeout=600)
            assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
