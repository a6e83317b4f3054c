"""FEM of the deformable PLA parts and the calibration of the DEM (DESIGN.md section 5).

- :mod:`~multiscale.fem.meshing`: gmsh recipes (disk, wall segment with hinges,
  hinge, rigid plate, a cell with its disks) with a parameter-keyed cache;
- :mod:`~multiscale.fem.materials`, :mod:`~multiscale.fem.elasticity`: 2D laws
  (plane stress / strain; linear and neo-Hookean) as scikit-fem forms;
- :mod:`~multiscale.fem.contact`: penalty contact, node to rigid plate and node
  to segment;
- :mod:`~multiscale.fem.solver`: the model and Newton load stepping;
- :mod:`~multiscale.fem.experiments`: the virtual experiments;
- :mod:`~multiscale.fem.cell`: one cell of the ring with its disks, in contact;
- :mod:`~multiscale.fem.calibrate`: spring fits and the calibration record;
- :mod:`~multiscale.fem.hertz`: closed forms.

This package does not import :mod:`multiscale.dem`.
"""

from multiscale.fem.cell import CellCurve, CellSetup, build_cell, pressure_ramp, shear_ramp
from multiscale.fem.experiments import (
    CASES,
    ContactCurve,
    ContactSetup,
    StructureCurve,
    contact_curve,
    hinge_bend,
    wall_pull,
)
from multiscale.fem.materials import Material
from multiscale.fem.solver import Model, NewtonOptions, Part, solve

__all__ = [
    "CASES",
    "CellCurve",
    "CellSetup",
    "ContactCurve",
    "ContactSetup",
    "Material",
    "Model",
    "NewtonOptions",
    "Part",
    "StructureCurve",
    "build_cell",
    "contact_curve",
    "hinge_bend",
    "pressure_ramp",
    "shear_ramp",
    "solve",
    "wall_pull",
]
