"""FEM of the deformable PLA parts and the calibration of the DEM (DESIGN.md section 5).

- :mod:`~multiscale.fem.meshing`: gmsh recipes (disk, wall segment with hinges,
  hinge, rigid plate, a cell with its disks) with a parameter-keyed cache;
- :mod:`~multiscale.fem.materials`, :mod:`~multiscale.fem.elasticity`: 2D laws
  (plane stress / strain; linear and neo-Hookean) as scikit-fem forms;
- :mod:`~multiscale.fem.contact`: penalty contact, node to rigid plate and node
  to segment;
- :mod:`~multiscale.fem.solver`: the model and Newton load stepping;
- :mod:`~multiscale.fem.experiments`: the virtual experiments;
- :mod:`~multiscale.fem.calibrate`: spring fits and the calibration record;
- :mod:`~multiscale.fem.hertz`: closed forms.

This package does not import :mod:`multiscale.dem`.
"""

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
    "ContactCurve",
    "ContactSetup",
    "Material",
    "Model",
    "NewtonOptions",
    "Part",
    "StructureCurve",
    "contact_curve",
    "hinge_bend",
    "solve",
    "wall_pull",
]
