"""Write ``reference_ramps.json``: the ramps that ``tests/ring/test_ramp.py`` reproduces.

Made with the code of commit 8ccc04c (before the ring package was split), from a copy of
that commit's package::

    git archive 8ccc04c multiscale | tar -x -C /tmp/old
    PYTHONPATH=/tmp/old python tests/ring/data/make_reference_ramps.py \
        tests/ring/data/reference_ramps.json

The import paths below exist in that commit and in the split package alike.
"""

import json
import sys

from multiscale.geometry import Ring
from multiscale.ring.loads import ShearSetup, bulk_loads, quasi_static, shear_loads
from multiscale.ring.model import RingModel, Stiffness


def main(path):
    model = RingModel.build(Ring(), "disk:45")
    bulk = quasi_static(model, bulk_loads(0.025, 4, unload=True))
    x = bulk.states[4]
    setup = ShearSetup.at(model, x)
    shear = quasi_static(model, shear_loads(0.025, 4.0, 2), x, shear=setup, kind="shear",
                         stability=True)
    small = RingModel.build(Ring(n_cells=8, outer_segments=2), "empty",
                            Stiffness.default(k_theta_nmm_per_rad=100.0))
    cord = quasi_static(small, bulk_loads(40.0, 3, kind="cord"), stability=True)
    out = {"made_by": "multiscale 8ccc04c (before the ring package was split)",
           "bulk": bulk.to_dict(), "shear": shear.to_dict(), "cord_small": cord.to_dict()}
    with open(path, "w", encoding="utf-8") as fh:
        json.dump(out, fh)


if __name__ == "__main__":
    main(sys.argv[1])
