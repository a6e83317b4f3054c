"""What the whole-ring export tests check of every part: its expected volume and that
PrusaSlicer slices it for the MK3S (test_default_ring.py, test_paper_cell.py)."""

import math
import subprocess

from multiscale.export import HingeLayout
from multiscale.export.printable import JointSpec

#: PrusaSlicer's settings of the paper's print: 20 % infill on the MK3S's 250 x 210 mm bed.
MK3S = ("--export-gcode", "--fill-density", "20%", "--bed-shape", "0x0,250x0,250x210,0x210")


def expected_volume_mm3(ring, result, part: str, disk_mm: float = 43.7) -> float:
    """Volume of one written part: the walls, an arc of cells with its pins and sockets,
    or a disk of ``disk_mm`` (as printed)."""
    layout, joint = HingeLayout(ring), JointSpec.of(ring)
    if part == "walls":
        return layout.wall_volume
    if part.startswith("arc_"):
        count = result.arcs[int(part.split("_")[1]) - 1][1]
        return (count / ring.n_cells * layout.wall_volume
                + 2 * (joint.pin_volume - joint.socket_volume))
    return math.pi * disk_mm**2 / 4 * ring.height


def slice_mk3s(prusa: str, stl, gcode) -> None:
    """Slice ``stl`` into ``gcode`` with PrusaSlicer; fails the test if it refuses."""
    run = subprocess.run([prusa, *MK3S, "--output", str(gcode), str(stl)],
                         capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
