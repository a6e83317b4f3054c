"""multiscale: FEM-plus-DEM model of tessellated granular metamaterials.

Rings of hinged PLA cells filled with a few disks (Pashine et al., Extreme
Mechanics Letters 63, 102055, 2023). Units throughout: mm, N, MPa.
"""

from multiscale.errors import (
    ConfigError,
    ConvergenceError,
    GeometryError,
    MultiscaleError,
    ParameterError,
)
from multiscale.geometry import Cell, ConvexPolygon, Ring

__version__ = "0.1.0"

__all__ = [
    "Cell",
    "ConfigError",
    "ConvergenceError",
    "ConvexPolygon",
    "GeometryError",
    "MultiscaleError",
    "ParameterError",
    "Ring",
    "__version__",
]
