"""Shared helpers of the ring tests."""

from multiscale.ring import RingModel
from multiscale.ring.structure import AsBuilt

#: The idealised ring (hinged bars, perfect, no clearance, no wall contact): the model
#: the tests of the bar-and-hinge mechanics and the stored ramps of before the beams use.
IDEAL = AsBuilt.ideal()


def build_ideal(*args, **kwargs) -> RingModel:
    """``RingModel.build`` of the idealised ring (:data:`IDEAL`)."""
    return RingModel.build(*args, as_built=IDEAL, **kwargs)
