"""packings.json records: round trip and selection by 'PATH:K'."""

import numpy as np
import pytest

from multiscale import ConfigError
from multiscale.dem.packing import Packing, packing_from_spec, read_packings, write_packings


def _packing(phi, n=3):
    return Packing(positions_mm=np.arange(2 * n, dtype=float).reshape(n, 2),
                   radii_mm=np.full(n, 1.5), phi=phi,
                   cell_vertices_mm=[[0, 0], [10, 0], [0, 10]], wall_thickness_mm=0.5,
                   pressure=1e-7, pp_contacts=[[0, 1]], pw_contacts=[[0, 2], [1, 0]],
                   rattlers=[2], count=4, first_trial=9)


def test_round_trip_and_selection(tmp_path):
    path = write_packings(tmp_path / "packings.json", [_packing(0.7), _packing(0.6)])
    back = read_packings(path)
    assert [p.phi for p in back] == [0.7, 0.6]
    a, b = _packing(0.7), back[0]
    for name in ("positions_mm", "radii_mm", "pp_contacts", "pw_contacts", "rattlers"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    assert b.count == 4 and b.first_trial == 9 and b.to_dict()["radius_mm"] == 1.5
    assert packing_from_spec(f"{path}:1").phi == 0.6
    assert packing_from_spec(str(path)).phi == 0.7
    with pytest.raises(ConfigError, match="does not exist"):
        packing_from_spec(f"{path}:5")


def test_malformed_file(tmp_path):
    path = tmp_path / "packings.json"
    path.write_text('[{"phi": 0.5}]')
    with pytest.raises(ConfigError, match="malformed"):
        read_packings(path)
