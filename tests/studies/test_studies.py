"""Studies end to end: a reduced study file runs through the command, its outputs
round-trip, the printed verdict is the one of summary.md, and a second run resumes."""

import io
import json
import os
import time
from contextlib import redirect_stderr, redirect_stdout
from pathlib import Path

import numpy as np
import pytest

from multiscale.cli import main
from multiscale.io.csv import read_csv
from multiscale.io.vtu import read_ramp_pvd, read_state_vtu
from multiscale.ring import Ramp
from multiscale.studies.pipeline import run_study
from multiscale.studies.spec import read_study

PACKING = Path(__file__).parents[1] / "dem" / "data" / "n7_packing.json"

REDUCED = """title = "reduced"
realisations = {{ bulk = 1, shear = 1 }}
friction = "none"               # the study's machinery, in seconds
[[configuration]]
name = "one 45 mm disk"
fill = "{fill}"
[bulk]
load = "cord"
max_pressure_mpa = 0.03
steps = 4
[shear]
pressures_mpa = [0.01, 0.02]
max_force_n = 6.0
steps = 3
force_window_n = [1.0, 6.0]
"""


def _command(*argv):
    out, err = io.StringIO(), io.StringIO()
    with redirect_stdout(out), redirect_stderr(err):
        status = main(list(argv))
    return status, out.getvalue(), err.getvalue()


@pytest.fixture(scope="module")
def reduced(tmp_path_factory):
    d = tmp_path_factory.mktemp("study")
    path = d / "reduced.toml"
    path.write_text(REDUCED.format(fill="disk:45"))
    out = d / "out"
    status, stdout, stderr = _command("study", str(path), "--out", str(out))
    assert status == 0
    return path, out, stdout, stderr


def test_the_study_writes_every_file(reduced):
    _, out, _, _ = reduced
    for name in ("table.csv", "table.json", "compression.csv"):  # the ensemble's
        assert (out / "one_45_mm_disk" / name).exists(), name
    d = out / "one_45_mm_disk" / "r0"
    for name in ("bulk.csv", "shear_0.01.csv", "shear_0.02.csv", "compression.csv",
                 "table.csv", "table.json", "bulk.json", "shear_0.01.json", "start.vtu",
                 "bulk_max_load.vtu", "shear_0.02_max_force.vtu", "bulk.pvd",
                 "shear_0.01.pvd", "shear_0.02.pvd"):
        assert (d / name).exists(), name
    bulk = json.loads((d / "bulk.json").read_text())
    series = read_ramp_pvd(d / "bulk.pvd")
    assert len(series) == len(bulk["steps"])  # one time step per load step
    assert all(vtu.exists() for _, vtu in series)
    for name in ("bulk.png", "shear.png", "single_disk.png", "g_over_b.png", "summary.md",
                 "table.csv", "table.json"):
        assert (out / name).exists(), name
        assert os.stat(out / name).st_mode & 0o777 == 0o644, name


def test_the_outputs_round_trip(reduced):
    _, out, _, _ = reduced
    d = out / "one_45_mm_disk" / "r0"
    bulk = Ramp.from_json(d / "bulk.json")
    curve = read_csv(d / "bulk.csv")
    a = bulk.column("cavity_area_mm2")
    assert np.allclose(curve["area_strain"], (a[0] - a) / a[0], rtol=1e-12, atol=1e-15)
    # 4 equal steps to 0.03 MPa and the two shear pressures, 0.01 and 0.02, and back
    assert len(curve["loading"]) == 13 and curve["loading"].sum() == 7
    vtu = read_state_vtu(d / "bulk_max_load.vtu")
    assert len(vtu["walls"]) == bulk.model["n_segments"] and len(vtu["disk_radii"]) == 16
    assert np.allclose(vtu["disk_radii"], 22.5 - 0.15)  # printed 0.3 mm smaller
    table = json.loads((d / "table.json").read_text())
    assert [r["pressure_mpa"] for r in table["rows"]] == [0.01, 0.02]
    assert table["as_built"]["seed"] == 0 and table["as_built"]["imperfection_mm"] == 0.3
    assert table["seed"] == 0 and table["realisation"] == 0 and table["sheared"]
    assert json.loads((d / "bulk.json").read_text())["seed"] == 0
    # the ensemble of one is its realisation, bit for bit
    ensemble = read_csv(d.parent / "table.csv")
    own = read_csv(d / "table.csv")
    for name in own:
        assert np.array_equal(ensemble[name], own[name], equal_nan=True), name
    assert np.all(ensemble["realisations_bulk"] == 1)
    assert np.all(np.isnan(ensemble["G_over_E_std"]))
    rows = read_csv(d / "table.csv")
    assert list(rows["pressure_mpa"]) == [0.01, 0.02]
    # G is not fitted (nan) where the frictionless ring never reaches the window
    assert np.allclose(rows["G_over_B"], rows["G_mpa"] / rows["B_mpa"], rtol=1e-14,
                       equal_nan=True)
    # sign conventions: the driven element moves along its direction at every loading
    # step, and a positive displacement gives a positive reaction and a positive strain
    # (signed along the imposed shear, never larger than its norm)
    for p in (0.01, 0.02):
        ramp = Ramp.from_json(d / f"shear_{p:g}.json")
        top = int(np.argmax(ramp.column("shear_force_n")))
        assert np.all(np.diff(ramp.column("shear_displacement_mm")[: top + 1]) > 0)
        assert np.all(ramp.column("shear_force_n")[1: top + 1] > 0)
        shear = read_csv(d / f"shear_{p:g}.csv")
        assert shear["strain"][1] > 0
        assert np.all(np.abs(shear["strain"]) <= shear["strain_norm"] + 1e-15)


def test_the_printed_verdict_is_that_of_the_summary(reduced):
    _, out, stdout, stderr = reduced
    summary = (out / "summary.md").read_text()
    assert "| one 45 mm disk | 0.01 |" in summary and "## Trends against P" in summary
    claims = [line[2:-1] for line in summary.splitlines() if line.startswith("- G")
              or line.startswith("- B")]
    assert len(claims) == 4 and claims[3].startswith("G nearly constant for the 45 mm")
    printed = stdout.splitlines()
    for claim in claims:
        assert f"  {claim}" in printed, claim
    caveats = [line for line in printed if line.startswith("caveat: ")]
    for caveat in caveats:
        assert f"- {caveat.removeprefix('caveat: ')}" in summary
    assert ("## Caveats" in summary) == bool(caveats)
    # the start line: one line on stderr, before the work, naming what runs
    assert stderr.count("\n") == 1 and "3 ramps" in stderr and "roughly" in stderr


def test_a_second_run_resumes_and_prints_json(reduced):
    path, out, _, _ = reduced
    t = time.perf_counter()
    status, stdout, _ = _command("study", str(path), "--out", str(out), "--json")
    assert status == 0 and time.perf_counter() - t < 10.0
    data = json.loads(stdout)
    assert [r["pressure_mpa"] for r in data["configurations"]["one 45 mm disk"]] == [0.01, 0.02]
    assert len(data["verdict"]) == 4 and isinstance(data["caveats"], list)
    assert "3 of 3 ramps read back" in (out / "summary.md").read_text()
    assert data["realisations"]["one 45 mm disk"] == {"bulk": 1, "shear": 1, "seeds": [0]}


def test_only_the_figures_asked_for_are_drawn(reduced, tmp_path):
    path, out, _, _ = reduced
    only = tmp_path / "only.toml"
    only.write_text(path.read_text() + '[output]\nfigures = ["g_over_b"]\n')
    for name in ("bulk.png", "shear.png", "single_disk.png", "g_over_b.png"):
        (out / name).unlink()
    result = run_study(read_study(only), out)
    assert result.reused == 3
    assert (out / "g_over_b.png").exists()
    assert not (out / "bulk.png").exists() and not (out / "shear.png").exists()
    assert not (out / "single_disk.png").exists()


@pytest.mark.slow
def test_the_seven_particle_ring_study(tmp_path):
    path = tmp_path / "seven.toml"
    path.write_text(REDUCED.format(fill=f"{PACKING}:0").replace("one 45 mm disk",
                                                                "7 particles"))
    result = run_study(read_study(path), tmp_path / "out")
    rows = result.analysis.configurations[0].rows
    assert len(rows) == 2 and all(r.mean("B_over_E") > 0 for r in rows)
