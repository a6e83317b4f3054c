"""The inferred paper's cell (studies/presets/paper_cell.toml) prints like the default ring
(slow: the whole ring is exported, about a minute on 2 cores)."""

import shutil
from pathlib import Path

import pytest

from multiscale.config import ring_from_config
from multiscale.export import DiskFill, assert_printable, export_printable, read_stl
from tests.export._whole_ring import expected_volume_mm3, slice_mk3s

PRESET = Path(__file__).resolve().parents[2] / "studies" / "presets" / "paper_cell.toml"


@pytest.mark.slow
def test_the_fitted_ring_exports_and_slices(tmp_path):
    ring = ring_from_config(PRESET)
    result = export_printable(ring, tmp_path, DiskFill.single(ring, 44.0), formats=("stl",))
    prusa = shutil.which("prusa-slicer")
    for f in result.files:
        expected = expected_volume_mm3(ring, result, f.part)
        assert_printable(*read_stl(f.path), expected, rtol=0.01, name=f.part)
        if not f.fits_bed:
            continue
        assert f.bbox_max[0] <= 250 and f.bbox_max[1] <= 210 and min(f.bbox_min) >= -1e-6
        if prusa:
            slice_mk3s(prusa, f.path, tmp_path / f"{f.part}.gcode")
