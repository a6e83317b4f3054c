"""Fills: the short forms, the packings shipped as package data, a user's own files, and
the messages for a bad packing index."""

import json
from importlib.resources import files
from pathlib import Path

import numpy as np
import pytest

from multiscale.cli import main
from multiscale.dem.packing import Packing, read_packings, write_packings
from multiscale.errors import ConfigError, ParameterError
from multiscale.geometry import Ring
from multiscale.ring import Fill
from multiscale.ring.fill import resolve_packings_path, shipped_packings

from .conftest import build_ideal

SHIPPED = Path(str(files("multiscale") / "data" / "packings"))


def one_disk_packing(ring: Ring, radius: float = 15.0) -> Packing:
    centre, _ = ring.cell.free_region.inscribed_circle()
    return Packing(positions_mm=[centre], radii_mm=[radius], phi=0.1,
                   cell_vertices_mm=ring.cell.centerline.vertices,
                   wall_thickness_mm=ring.wall_thickness)


def test_the_package_ships_the_6_and_7_disk_packings():
    shipped = shipped_packings()
    assert set(shipped) >= {"N6", "N7"}
    assert shipped["N7"] == SHIPPED / "N7" / "packings.json"
    assert all(p.n_disks == 7 for p in read_packings(shipped["N7"]))
    assert all(p.n_disks == 6 for p in read_packings(shipped["N6"]))


@pytest.mark.parametrize("spec, n, phi", [("studies/packings/N7/packings.json:0", 7, 0.6927),
                                          ("studies/packings/N6/packings.json:0", 6, 0.6679),
                                          ("studies/packings/N6/packings.json:1", 6, 0.6678),
                                          ("elsewhere/packings/N7/packings.json", 7, 0.6927)])
def test_a_study_path_resolves_to_the_package_data_from_any_directory(tmp_path, monkeypatch,
                                                                       spec, n, phi):
    """The study files' and ``multiscale run``'s paths read the shipped file, not a copy in
    a checkout (the tests' directory is not the repository's)."""
    monkeypatch.chdir(tmp_path)
    path = spec.rpartition(":")[0] if spec.count(":") else spec
    assert resolve_packings_path(path) == SHIPPED / f"N{n}" / "packings.json"
    model = build_ideal(fill=spec)
    assert model.n_disks == n * model.ring.n_cells
    assert model.packing_fraction == pytest.approx(phi, abs=1e-4)


def test_a_users_own_file_is_read_as_given_even_where_a_shipped_one_has_its_name(
        tmp_path, monkeypatch):
    ring = Ring()
    own = tmp_path / "packings" / "N7" / "packings.json"
    write_packings(own, [one_disk_packing(ring)])
    monkeypatch.chdir(tmp_path)
    assert resolve_packings_path("packings/N7/packings.json") == Path("packings/N7/packings.json")
    model = build_ideal(ring, "packings/N7/packings.json:0")
    assert model.n_disks == ring.n_cells
    assert np.allclose(model.radii_mm, 15.0)
    absolute = build_ideal(ring, f"{own}:0")
    assert np.array_equal(absolute.disk_positions_mm, model.disk_positions_mm)


@pytest.mark.parametrize("offset", [None, 0, 1000])
def test_a_bad_packing_index_names_the_indices_that_exist(offset):
    """-1, the number of packings (one past the last) and far beyond."""
    n = len(read_packings(SHIPPED / "N7" / "packings.json"))
    index = -1 if offset is None else n + offset
    with pytest.raises(ConfigError, match=rf"no packing {index}; .* holds {n} "
                                          rf"\(indices 0\.\.{n - 1}\)"):
        build_ideal(fill=f"{SHIPPED / 'N7' / 'packings.json'}:{index}")


def test_a_bad_index_on_the_command_line_is_one_line_and_exit_2(tmp_path, capsys):
    ring = Ring()
    path = write_packings(tmp_path / "packings.json", [one_disk_packing(ring),
                                                       one_disk_packing(ring, 14.0)])
    assert main(["bulk", "--fill", f"{path}:-1", "--steps", "1"]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err
    assert err.startswith("multiscale: error: fill ")
    assert "there is no packing -1" in err and "holds 2 (indices 0..1)" in err


def test_malformed_and_missing_packing_paths():
    with pytest.raises(ParameterError, match="index 'abc' is not an integer"):
        Fill.parse("a/packings.json:abc")
    with pytest.raises(ConfigError, match="ships only .*packings/N7/packings.json"):
        build_ideal(fill="studies/packings/N99/packings.json:0")
    with pytest.raises(ConfigError, match="does not exist"):
        build_ideal(fill="/nowhere/packings/N7/packings.json:0")
    with pytest.raises(ParameterError, match="has no packing file"):
        Fill.parse("disk:44").read_packing()


def test_a_packing_with_a_negative_radius_is_refused(tmp_path):
    """Issue 10: negative radii in a packings.json were taken as they were."""
    ring = Ring()
    good = one_disk_packing(ring).to_dict()
    good["radii_mm"] = [-15.0]
    path = tmp_path / "packings.json"
    path.write_text(json.dumps([good]))
    with pytest.raises(ConfigError, match=r"radii_mm.*> 0 mm \(got \[-15\.0\]\)"):
        build_ideal(ring, f"{path}:0")


