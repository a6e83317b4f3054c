"""Printable geometry: the wall ring with its flexure hinges and the disks, as STL, 3MF, STEP.

- :mod:`~multiscale.export.hinges`: where the hinge necks sit, the footprint's exact area;
- :mod:`~multiscale.export.disks`: the disks of a packing (or one per cell), printed smaller
  by a clearance;
- :mod:`~multiscale.export.layout`: beds, fitting, the split into arcs, plates;
- :mod:`~multiscale.export.printable`: the OpenCASCADE solids and :func:`export_printable`;
- :mod:`~multiscale.export.files`: binary STL and 3MF;
- :mod:`~multiscale.export.check`: closed, manifold, outward, volume.
"""

from multiscale.export.check import MeshCheck, assert_printable, check_mesh
from multiscale.export.disks import DEFAULT_CLEARANCE_MM, DiskFill
from multiscale.export.files import read_stl, write_3mf, write_stl
from multiscale.export.hinges import HingeLayout
from multiscale.export.layout import Bed, fit_on_bed, split_into_arcs
from multiscale.export.printable import ExportResult, WrittenFile, export_printable

__all__ = [
    "DEFAULT_CLEARANCE_MM",
    "Bed",
    "DiskFill",
    "ExportResult",
    "HingeLayout",
    "MeshCheck",
    "WrittenFile",
    "assert_printable",
    "check_mesh",
    "export_printable",
    "fit_on_bed",
    "read_stl",
    "split_into_arcs",
    "write_3mf",
    "write_stl",
]
