"""Discrete element model: contact potentials, virial stress, FIRE minimisation."""

from multiscale.dem.contacts import (
    Contacts,
    EnergyForces,
    Potential,
    Walls,
    all_pairs,
    contacts,
    disk_wall_pairs,
    energy,
    energy_and_forces,
)
from multiscale.dem.fire import (
    FireParams,
    FireState,
    MinimizeResult,
    fire_init,
    fire_step,
    minimize,
)
from multiscale.dem.relax import natural_time_step, relax_disks
from multiscale.dem.stress import Stress, virial_stress

__all__ = [
    "Contacts",
    "EnergyForces",
    "FireParams",
    "FireState",
    "MinimizeResult",
    "Potential",
    "Stress",
    "Walls",
    "all_pairs",
    "contacts",
    "disk_wall_pairs",
    "energy",
    "energy_and_forces",
    "fire_init",
    "fire_step",
    "minimize",
    "natural_time_step",
    "relax_disks",
    "virial_stress",
]
