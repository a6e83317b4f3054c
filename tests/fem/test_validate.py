"""multiscale validate: one cell in the FEM and the DEM (reduced: coarse mesh, 2 steps)."""

import numpy as np
import pytest

from multiscale.cli import main
from multiscale.dem.packing import read_packings, shipped_packings
from multiscale.fem.validate import (
    AREA_TOLERANCE,
    FORCE_TOLERANCE,
    CellComparison,
    summary_text,
    validate_cell,
)
from multiscale.io.csv import read_csv


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    packing = read_packings(shipped_packings()["N7"])[0]
    out = tmp_path_factory.mktemp("validate")
    return validate_cell(packing.positions_mm, 2.0 * packing.radii_mm, [0.01, 0.02], out), out


def test_the_comparison_writes_its_files_and_they_read_back(run):
    result, out = run
    for name in ("comparison.csv", "curves.png", "forces.png", "fem.pvd", "fem.csv",
                 "summary.md"):
        assert (out / name).stat().st_size > 0, name
    table = read_csv(out / "comparison.csv")
    np.testing.assert_allclose(table["pressure_mpa"], [0.01, 0.02])
    np.testing.assert_allclose(table["dem_inward_displacement_mm"], result.dem_inward_mm)
    np.testing.assert_allclose(table["fem disk 0-disk 1 N"], result.force("fem", "disk 0-disk 1"))
    assert (out / "summary.md").read_text() == summary_text(result)


def test_both_models_load_the_main_chain_and_bow_the_outer_wall_in(run):
    """Physics both must share: the outer wall moves inward more at the larger pressure,
    and the chain from the outer wall's middle (disk 0 on wall 2) through disks 1 and 6
    carries more force at 0.02 MPa than at 0.01 MPa in both."""
    result, _ = run
    for inward in (result.fem_inward_mm, result.dem_inward_mm):
        assert 0 < inward[0] < inward[1]
    for which in ("fem", "dem"):
        for key in ("disk 0-wall 2", "disk 0-disk 1", "disk 1-disk 6"):
            f = result.force(which, key)
            assert 0 < f[0] < f[1], (which, key, f)


def _comparison(fem_area, dem_area, fem_forces, dem_forces):
    p = np.array([0.01])
    return CellComparison(p, np.ones(1), np.ones(1), np.array([fem_area]),
                          np.array([dem_area]),
                          {k: np.array([v]) for k, v in fem_forces.items()},
                          {k: np.array([v]) for k, v in dem_forces.items()}, 1.0, 0.1, 10,
                          np.array([3]))


def test_the_verdict_reads_the_targets():
    ok = _comparison(-2.0, -2.0 * (1 + 0.9 * AREA_TOLERANCE), {"a": 1.0, "b": 0.5, "c": 0.01},
                     {"a": 1.0 * (1 + 0.9 * FORCE_TOLERANCE), "b": 0.5, "c": 1.0})
    v = ok.verdict()
    assert v["area_met"] and v["forces_met"]
    assert set(v["force_errors"]) == {"a", "b"}  # c carries 1 % of the largest FEM force
    bad = _comparison(-2.0, -2.0 * (1 + 1.1 * AREA_TOLERANCE), {"a": 1.0},
                      {"a": 1.0 * (1 - 1.1 * FORCE_TOLERANCE)})
    v = bad.verdict()
    assert not v["area_met"] and not v["forces_met"]
    assert v["worst_force_error"] == pytest.approx(1.1 * FORCE_TOLERANCE)


@pytest.mark.parametrize("argv, words", [
    (["--pressures", "-0.01"], "> 0"),
    (["--fill", "N9"], "N7"),
    (["--fill", "disk:50"], "largest"),
    (["--fill", "disk:big"], "diameter"),
    (["--fill", "N7:99"], "entry"),
])
def test_bad_input_is_one_line_and_status_2(tmp_path, capsys, argv, words):
    assert main(["validate", *argv, "--out", str(tmp_path / "v")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and words in err, err


def test_the_necks_at_their_printed_place_bring_the_dem_nearer_the_fem(run):
    """The idealisation behind the DEM's misfit (docs/fem.md): with its hinges at the
    nodes the DEM cell is too soft (a snap between 0.0095 and 0.01 MPa); with each neck
    at its printed place, 4.3 mm along the wall on a rigid hub, the outer wall's
    displacement and the worst load-bearing contact force come nearer the FEM's at every
    pressure, and the cell's area shrinks steadily with P as the FEM's does (the hinged
    DEM's snap leaves its area change at 0.02 MPa below that at 0.01: near the FEM's
    there by chance, 3 % nearer than the necked DEM's)."""
    from multiscale.ring.cell import one_cell, pressure_ramp

    result, _ = run
    packing = read_packings(shipped_packings()["N7"])[0]
    necks = pressure_ramp(one_cell(packing.positions_mm, 2.0 * packing.radii_mm,
                                   hinge_at_neck=True), result.pressure_mpa)
    with_necks = CellComparison(result.pressure_mpa, result.fem_inward_mm,
                                necks.inward_displacement_mm, result.fem_area_change_mm2,
                                necks.area_change_mm2, result.fem_forces_n,
                                necks.contact_forces_n, result.fem_seconds, 0.0,
                                result.n_unknowns, result.factorisations, True)
    off = lambda dem, fem: np.abs(dem / fem - 1.0)  # noqa: E731
    assert np.all(off(with_necks.dem_inward_mm, result.fem_inward_mm)
                  < off(result.dem_inward_mm, result.fem_inward_mm))
    assert np.all(np.diff(result.fem_area_change_mm2) < 0)
    assert np.all(np.diff(with_necks.dem_area_change_mm2) < 0)
    assert (off(with_necks.dem_area_change_mm2, result.fem_area_change_mm2)[0]
            < off(result.dem_area_change_mm2, result.fem_area_change_mm2)[0])
    assert (with_necks.verdict()["worst_force_error"]
            < result.verdict()["worst_force_error"])


# ------------------------------------------------------------------------- the ring
RING_PRESSURES = [0.005, 0.01, 0.015, 0.02]


@pytest.fixture(scope="module")
def ring_run(tmp_path_factory):
    from multiscale.fem.validate import validate_ring

    out = tmp_path_factory.mktemp("validate_ring")
    return validate_ring(45.0, RING_PRESSURES, load="cord", out_dir=out), out


def test_the_ring_comparison_writes_its_files_and_they_read_back(ring_run):
    from multiscale.fem.validate import ring_summary_text

    result, out = ring_run
    for name in ("comparison.csv", "curves.png", "fem.pvd", "fem.csv", "summary.md"):
        assert (out / name).stat().st_size > 0, name
    table = read_csv(out / "comparison.csv")
    np.testing.assert_allclose(table["pressure_mpa"], [0.0] + RING_PRESSURES)
    np.testing.assert_allclose(table["dem necks B_mpa"][1:], result.necks.dem_b_mpa[1:])
    np.testing.assert_allclose(table["fem_B_mpa"][1:], result.fem.bulk_modulus()[1:],
                               rtol=1e-12)
    assert (out / "summary.md").read_text() == ring_summary_text(result)


def test_under_the_cord_the_necked_dem_has_the_fems_b_within_10_percent(ring_run):
    """The issue's target for the ring with one 45 mm disk per cell, under the cord (the
    paper's load) and at low pressure, where neither model has buckled: the DEM with its
    hinges at the printed necks within 10 % of the FEM's B (measured 1.04-1.05), the DEM
    with its hinges at the nodes too soft by more (0.68-0.72: the inner wall's span
    node to node, 40 mm, where the print's bends between necks 35.4 mm apart)."""
    from multiscale.fem.validate import B_TOLERANCE

    result, _ = ring_run
    loaded = result.necks.pressure_mpa > 0
    assert np.all(result.necks.unbuckled) and np.all(result.nodes.unbuckled)
    assert np.all(np.abs(result.necks.ratio[loaded] - 1.0) <= B_TOLERANCE)
    assert np.all(result.nodes.ratio[loaded] < 1.0 - B_TOLERANCE)
    assert result.within_range(result.necks) == (RING_PRESSURES[0], RING_PRESSURES[-1])
    assert np.isnan(result.within_range(result.nodes)[0])


@pytest.mark.parametrize("argv, words", [
    (["--fill", "N7"], "one disk per cell"),
    (["--fill", "disk:60"], "0 < D"),
    (["--fill", "disk:"], "0 < D"),
    (["--pressures", "0"], "> 0"),
])
def test_bad_ring_input_is_one_line_and_status_2(tmp_path, capsys, argv, words):
    assert main(["validate", "--ring", *argv, "--out", str(tmp_path / "v")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and words in err, err


def test_with_large_rotations_the_necked_dem_keeps_the_fems_b_to_0_045_mpa(tmp_path, capsys):
    """``multiscale validate --ring --large-rotations``: the FEM geometrically nonlinear,
    as the DEM is. With one 45 mm disk per cell under the cord the necked DEM's B stays
    within 10 % of it up to 0.045 MPa (beyond, the FEM's hubs give way faster: its B
    falls to 3.3 MPa at 0.07 MPa, the DEM's to 11.4; docs/fem_ring.md)."""
    from multiscale.fem.validate import B_TOLERANCE

    out = tmp_path / "v"
    pressures = ["0.01", "0.02", "0.03", "0.04", "0.045"]
    assert main(["validate", "--ring", "--large-rotations", "--pressures", *pressures,
                 "--out", str(out), "-q"]) == 0
    table = read_csv(out / "comparison.csv")
    assert "large rotations" in (out / "summary.md").read_text()
    ratio = np.asarray(table["dem necks over_fem"][1:], dtype=float)
    assert np.all(np.abs(ratio - 1.0) <= B_TOLERANCE), ratio


def test_with_friction_both_models_stiffen_and_the_area_change_meets_its_target(run):
    """``validate --friction 0.3 --hinge-at-neck``: Coulomb friction in both (the FEM's
    penalty friction with its disks held from turning, the DEM's tangential springs with
    turning disks). Friction adds resistance: the outer wall comes in less than without
    it, in both; the cell's area change, DEM against FEM, is within the 10 % target
    (measured 8 %). The contact forces are not: a frictional network is statically
    indeterminate and path dependent (the FEM's disk 4 carries nothing, the DEM's 2 N)."""
    from multiscale.ring.cell import one_cell, pressure_ramp

    frictionless, _ = run
    packing = read_packings(shipped_packings()["N7"])[0]
    rubbing = validate_cell(packing.positions_mm, 2.0 * packing.radii_mm, [0.01, 0.02],
                            hinge_at_neck=True, friction=0.3)
    necks = pressure_ramp(one_cell(packing.positions_mm, 2.0 * packing.radii_mm,
                                   hinge_at_neck=True), [0.01, 0.02])
    assert rubbing.fem_inward_mm[-1] < frictionless.fem_inward_mm[-1]
    assert rubbing.dem_inward_mm[-1] < necks.inward_displacement_mm[-1]
    assert rubbing.verdict()["area_met"]


def test_in_shear_the_dem_cell_is_within_10_percent_of_the_fem_and_the_walls_set_it():
    """The cell sheared (outer hubs moved along the tangent, inner held, at 0.01 MPa): the
    DEM's stiffness within 10 % of the FEM's (measured 0.92 hinges at the nodes, 0.94 at
    the necks), the hand estimate of the radial walls' stretch (they lean 11.25 deg off
    the axis) and bending within 5 % (0.98); the disks add nothing: the empty DEM cell
    is as stiff to 2 %."""
    from multiscale.fem.validate import validate_shear
    from multiscale.ring.cell import one_cell, shear_ramp

    packing = read_packings(shipped_packings()["N7"])[0]
    shears = [0.02, 0.04, 0.06]
    stiffness = {}
    for neck in (False, True):
        result = validate_shear(packing.positions_mm, 2.0 * packing.radii_mm, shears,
                                hinge_at_neck=neck)
        fem, dem = result.stiffness("fem"), result.stiffness("dem")
        assert abs(dem / fem - 1.0) < 0.10, (neck, dem, fem)
        assert abs(result.estimate_n_per_mm / fem - 1.0) < 0.05
        stiffness[neck] = dem
    empty = shear_ramp(one_cell(np.zeros((0, 2)), np.zeros(0)), shears, pressure_mpa=0.01)
    on = empty.shear_mm != 0.0
    slope = np.polyfit(empty.shear_mm[on], empty.shear_force_n[on], 1)[0]
    assert slope == pytest.approx(stiffness[False], rel=0.02)


def test_the_cells_response_does_not_hang_on_the_contact_law():
    """Linear springs or the power law fitted to the same FEM (``--contact-law``): the
    DEM cell's displacement and area change agree to 1 % at 0.01 and 0.02 MPa (the
    contacts are some 100 times stiffer than the walls' bending: the walls and hinges
    set the cell's response)."""
    from multiscale.ring.calibrated import StiffnessChoice
    from multiscale.ring.cell import one_cell, pressure_ramp

    packing = read_packings(shipped_packings()["N7"])[0]
    ramps = [pressure_ramp(one_cell(packing.positions_mm, 2.0 * packing.radii_mm,
                                    stiffness=StiffnessChoice(contact_law=law),
                                    hinge_at_neck=True), [0.01, 0.02])
             for law in ("linear", "power")]
    np.testing.assert_allclose(ramps[0].inward_displacement_mm,
                               ramps[1].inward_displacement_mm, rtol=0.01)
    np.testing.assert_allclose(ramps[0].area_change_mm2, ramps[1].area_change_mm2, rtol=0.01)
    assert not np.array_equal(ramps[0].area_change_mm2, ramps[1].area_change_mm2)
