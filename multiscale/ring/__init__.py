"""The ring model: walls, hinges and disks of the whole ring, its loads and quasi-static ramps.

Modules, one concept each:

- :mod:`~multiscale.ring.stiffness`: :class:`Stiffness`, the springs of the model;
- :mod:`~multiscale.ring.fill`: :class:`Fill`, what fills the cells (``packings.json:K``,
  ``random:25``, ``disk:44.5``, ``empty``), and the shipped packings;
- :mod:`~multiscale.ring.model`: :class:`RingModel`, the state layout, energy and forces,
  measures of a state (cavity, cord, contacts, bond forces);
- :mod:`~multiscale.ring.friction`: :class:`Friction`, Coulomb contacts with history,
  turning disks, the substrate's drag; :class:`FrictionState`, the history a ramp carries;
- :mod:`~multiscale.ring.relax`: the FIRE relaxation under one load (:class:`Relaxation`);
- :mod:`~multiscale.ring.checks`: collapse checks, the Hessian and unstable modes;
- :mod:`~multiscale.ring.loads`: :class:`Load`, the shear set-up, bulk and shear load paths;
- :mod:`~multiscale.ring.ramp`: :func:`quasi_static` and its records (:class:`Ramp`,
  :class:`StepRecord`);
- ``_kernels`` (compiled energy, forces, FIRE loop, checks) and ``_cell`` (one cell at a
  fixed contact network) are private.
"""

from multiscale.ring.fill import Fill
from multiscale.ring.friction import Friction, FrictionState
from multiscale.ring.loads import Load, ShearSetup, bulk_loads, kernel_load, shear_loads
from multiscale.ring.model import PART_NAMES, RingModel
from multiscale.ring.ramp import CONTACT_THRESHOLD_N, Ramp, StepRecord, quasi_static
from multiscale.ring.relax import FORCE_TOLERANCE_N, Relaxation
from multiscale.ring.stiffness import Stiffness

__all__ = [
    "CONTACT_THRESHOLD_N",
    "FORCE_TOLERANCE_N",
    "PART_NAMES",
    "Fill",
    "Friction",
    "FrictionState",
    "Load",
    "Ramp",
    "Relaxation",
    "RingModel",
    "ShearSetup",
    "Stiffness",
    "StepRecord",
    "bulk_loads",
    "kernel_load",
    "quasi_static",
    "shear_loads",
]
