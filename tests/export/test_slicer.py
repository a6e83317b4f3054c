"""The files slice in PrusaSlicer at 20% infill on the MK3S bed (skipped without it).

Install: ``apt-get install prusa-slicer`` (Debian/Ubuntu) or the AppImage from Prusa.
"""

import shutil
import subprocess

import pytest

from .conftest import file_of

PRUSA = shutil.which("prusa-slicer")
pytestmark = pytest.mark.skipif(PRUSA is None, reason="prusa-slicer is not on PATH")


def _slice(path, tmp_path, bed):
    gcode = tmp_path / (path.stem + ".gcode")
    cmd = [PRUSA, "--export-gcode", "--fill-density", "20%", "--bed-shape",
           f"0x0,{bed.width_mm:g}x0,{bed.width_mm:g}x{bed.depth_mm:g},0x{bed.depth_mm:g}",
           "--output", str(gcode), str(path)]
    run = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
    assert gcode.stat().st_size > 1000
    return gcode.read_text(errors="replace")


def test_disk_and_arc_stl_slice(plate, tmp_path):
    for name in ("disk.stl", "arc_1.stl"):
        gcode = _slice(file_of(plate, name).path, tmp_path, plate.bed)
        assert "G1" in gcode


def test_a_plate_3mf_slices(plate, tmp_path):
    smallest = min((f for f in plate.files if f.path.suffix == ".3mf"),
                   key=lambda f: f.volume_mm3)
    assert "G1" in _slice(smallest.path, tmp_path, plate.bed)
