"""packings.json records: round trip and selection by 'PATH:K'."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from multiscale import ConfigError
from multiscale.dem.packing import (
    Packing,
    packing_from_spec,
    read_packings,
    shipped_packings,
    write_packings,
)

ROOT = Path(__file__).resolve().parents[2]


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


def test_a_missing_field_is_named(tmp_path):
    path = tmp_path / "packings.json"
    path.write_text('[{"phi": 0.5}]')
    with pytest.raises(ConfigError, match=r"entry 0 of .*packings.json.*: field 'positions_mm' "
                                          r"is missing"):
        read_packings(path)


def _entry(**changes):
    data = _packing(0.7).to_dict()
    for key, value in changes.items():
        if "." in key:
            outer, inner = key.split(".")
            data[outer] = {**data[outer], inner: value}
        else:
            data[key] = value
    return data


@pytest.mark.parametrize("changes, field, problem", [
    ({"radii_mm": [1.5, -1.0, 1.5]}, "radii_mm", "must be finite and > 0 mm"),
    ({"radii_mm": None, "radius_mm": 0.0}, "radii_mm", "must be finite and > 0 mm"),
    ({"radii_mm": [1.5, float("nan"), 1.5]}, "radii_mm", "must be finite and > 0 mm"),
    ({"positions_mm": [[0, 1], [2, float("nan")], [4, 5]]}, "positions_mm", "must be finite"),
    ({"positions_mm": [[0, 1], [2], [4, 5]]}, "positions_mm", "is malformed"),
    ({"positions_mm": "here"}, "positions_mm", "is malformed"),
    ({"phi": float("nan")}, "phi", "packing fraction in [0, 1]"),
    ({"phi": 1.7}, "phi", "packing fraction in [0, 1]"),
    ({"phi": "dense"}, "phi", "is malformed"),
    ({"count": 0}, "count", "integer >= 1"),
    ({"count": 2.5}, "count", "is malformed"),
    ({"cell.wall_thickness_mm": -0.5}, "cell.wall_thickness_mm", "finite and >= 0 mm"),
    ({"cell.vertices_mm": [[0, 0], [1, 0]]}, "cell.vertices_mm", "at least 3 finite"),
    ({"contacts.particle_particle": [[0, 7]]}, "contacts.particle_particle", "outside 0..2"),
    ({"contacts.particle_wall": [[0, 3]]}, "contacts.particle_wall", "walls outside 0..2"),
    ({"rattlers": [-1]}, "rattlers", "outside 0..2"),
])
def test_bad_entries_are_refused_naming_file_entry_and_field(tmp_path, changes, field, problem):
    path = tmp_path / "p.json"
    good = _packing(0.8).to_dict()
    path.write_text(json.dumps([good, _entry(**changes)]))
    with pytest.raises(ConfigError) as info:
        read_packings(path)
    message = str(info.value)
    assert message.startswith(f"entry 1 of {str(path)!r}: field {field!r}")
    assert problem in message


def test_an_entry_that_is_not_an_object(tmp_path):
    path = tmp_path / "p.json"
    path.write_text("[[1, 2]]")
    with pytest.raises(ConfigError, match=r"entry 0 of .*: field 'entry' is not a JSON object"):
        read_packings(path)


def test_index_errors_name_the_index(tmp_path):
    path = write_packings(tmp_path / "p.json", [_packing(0.7)])
    with pytest.raises(ConfigError, match="the packing index -1 is negative; K counts from 0"):
        packing_from_spec(f"{path}:-1")
    with pytest.raises(ConfigError, match="the packing index 'first' is not an integer"):
        packing_from_spec(f"{path}:first")
    with pytest.raises(ConfigError, match="holds 1 packings"):
        packing_from_spec(f"{path}:1")


def test_cli_show_refuses_a_negative_radius_in_one_line(tmp_path):
    bad = _entry(radii_mm=[1.5, -2.0, 1.5])
    (tmp_path / "packings.json").write_text(json.dumps([bad]))
    proc = subprocess.run([sys.executable, "-m", "multiscale", "show", str(tmp_path)],
                          capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert proc.returncode == 2 and proc.stderr.count("\n") == 1
    assert "entry 0 of" in proc.stderr and "'radii_mm'" in proc.stderr
    assert not (tmp_path / "gallery.png").exists()


def test_a_shipped_packings_path_resolves_from_any_directory(tmp_path, monkeypatch):
    """The study files' and README's ``studies/packings/N7/packings.json:0`` reads the one
    stored copy (package data) wherever the command runs, e.g. ``multiscale export --fill``."""
    monkeypatch.chdir(tmp_path)
    packing = packing_from_spec("studies/packings/N7/packings.json:0")
    assert packing.n_disks == 7
    assert packing.phi == read_packings(shipped_packings()["N7"])[0].phi
