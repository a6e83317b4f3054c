"""The files slice in PrusaSlicer at 20% infill on the MK3S bed, as written.

Skipped only when ``prusa-slicer`` is not on PATH (``.ci/run`` installs it where it
can: ``apt-get install prusa-slicer``, or the AppImage from Prusa). PrusaSlicer does
not turn or move a part to make it fit: it refuses one that lies off the bed
("Objects could not fit on the bed"), so this checks the placement on the bed too.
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
    assert run.returncode == 0, f"{path.name}: " + run.stdout[-2000:] + run.stderr[-2000:]
    assert gcode.stat().st_size > 1000
    return gcode.read_text(errors="replace")


def test_every_stl_that_fits_the_bed_slices_as_written(assembled, tmp_path):
    stls = [f for f in assembled.files if f.path.suffix == ".stl"]
    fitting = [f for f in stls if f.fits_bed]
    # the 4-cell ring (300 mm) does not fit: its walls are written, the arcs and disk fit
    assert {f.part for f in stls} - {f.part for f in fitting} == {"walls"}
    assert len(fitting) == len(assembled.arcs) + 1
    for f in fitting:
        assert "G1" in _slice(f.path, tmp_path, assembled.bed)


def test_a_part_off_the_bed_is_refused(assembled, tmp_path):
    """The check above can fail: the walls, larger than the bed, are refused."""
    walls = file_of(assembled, "walls.stl")
    gcode = tmp_path / "walls.gcode"
    bed = assembled.bed
    run = subprocess.run([PRUSA, "--export-gcode", "--bed-shape",
                          f"0x0,{bed.width_mm:g}x0,{bed.width_mm:g}x{bed.depth_mm:g},"
                          f"0x{bed.depth_mm:g}", "--output", str(gcode), str(walls.path)],
                         capture_output=True, text=True, timeout=300)
    assert run.returncode != 0 or not gcode.exists()


def test_a_plate_3mf_slices(plate, tmp_path):
    smallest = min((f for f in plate.files if f.path.suffix == ".3mf"),
                   key=lambda f: f.volume_mm3)
    assert "G1" in _slice(smallest.path, tmp_path, plate.bed)
