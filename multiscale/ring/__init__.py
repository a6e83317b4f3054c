"""The ring model: walls, hinges and disks of the whole ring, its loads and quasi-static ramps."""

from multiscale.ring.loads import Load, Ramp, ShearSetup, bulk_loads, quasi_static, shear_loads
from multiscale.ring.model import Fill, RingModel, Stiffness

__all__ = [
    "Fill",
    "Load",
    "Ramp",
    "RingModel",
    "ShearSetup",
    "Stiffness",
    "bulk_loads",
    "quasi_static",
    "shear_loads",
]
