"""Shared helpers of the ring tests."""

from multiscale.ring import RingModel, Stiffness
from multiscale.ring.structure import AsBuilt

#: The idealised ring (hinged bars, perfect, no clearance, no wall contact): the model
#: the tests of the bar-and-hinge mechanics and the stored ramps of before the beams use.
IDEAL = AsBuilt.ideal()


def build_ideal(ring=None, fill="empty", stiffness=None, seed=0) -> RingModel:
    """``RingModel.build`` of the idealised ring (:data:`IDEAL`), with the closed-form
    stiffnesses unless others are given (the model those tests were written for)."""
    stiffness = Stiffness.default() if stiffness is None else stiffness
    return RingModel.build(ring, fill, stiffness, seed, as_built=IDEAL)
