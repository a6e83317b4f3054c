"""The jamming protocol: target pressure, mechanical stability, the fast path's fidelity."""

import numpy as np
import pytest

from multiscale import ParameterError
from multiscale.config import cell_from_config
from multiscale.dem import Potential, Walls, contacts, virial_stress
from multiscale.dem.jamming import JammingParams, find_rattlers, jam, trial_seed
from multiscale.dem.newton import hessian
from multiscale.geometry import Cell, Ring

CELL = Ring().cell
P_T = 1e-7


def _check_jammed(result, cell):
    """|P - P_t| / P_t < 1e-4 (recomputed independently) and mechanically stable."""
    assert result.valid, result.reason
    walls = Walls.of_cell(cell)
    pot = Potential(eps_pp=1.0, eps_pb=1.0, alpha=2.0)
    c = contacts(result.positions_mm, result.radii_mm, walls, pot)
    sigma = 2.0 * result.radii_mm.mean()
    pressure = virial_stress(c, cell.free_area).pressure * sigma**2
    assert abs(pressure - P_T) / P_T < 1e-4
    assert pressure == pytest.approx(result.pressure, rel=1e-9)
    # every disk that is not a rattler has at least three contacts with non-rattlers/walls
    rattlers = set(result.rattlers.tolist())
    keep = [i for i in range(len(result.radii_mm)) if i not in rattlers]
    z = np.zeros(len(result.radii_mm), int)
    for j, k in c.pp_pairs:
        if j not in rattlers and k not in rattlers:
            z[j] += 1
            z[k] += 1
    for j, _ in c.pw_pairs:
        z[j] += 1
    assert np.all(z[keep] >= 3)
    # the Hessian on the non-rattlers has no negative eigenvalue beyond round-off
    h = hessian(result.positions_mm, result.radii_mm, walls, pot)
    dofs = np.ravel([[2 * i, 2 * i + 1] for i in keep])
    lam = np.linalg.eigvalsh(h[np.ix_(dofs, dofs)])
    assert lam[0] > -1e-9 * lam[-1]
    # disks stay inside the free region (up to the overlap at P_t)
    inside = cell.free_region.signed_distances(result.positions_mm) - result.radii_mm
    assert np.all(inside > -1e-5 * sigma)


@pytest.mark.parametrize("n_disks", [2, 3, 6, 7])
def test_jammed_packings_meet_the_target_and_are_stable(n_disks):
    for trial in range(6):
        _check_jammed(jam(CELL, n_disks, seed=trial_seed(11, trial)), CELL)


def test_one_disk_jams_at_the_largest_disk_that_fits():
    r = jam(CELL, 1, seed=3)
    _check_jammed(r, CELL)
    assert 2 * r.radii_mm[0] == pytest.approx(45.0, abs=0.01)
    assert 2 * r.radii_mm[0] == pytest.approx(CELL.largest_disk_diameter, rel=1e-5)


def test_polydisperse_disks_in_a_users_cell(tmp_path):
    cfg = tmp_path / "cell.toml"
    cfg.write_text("vertices = [[0, 0], [40, 0], [44, 30], [-3, 28]]\nwall_thickness = 1.0\n")
    cell = cell_from_config(cfg)
    assert cell.wall_thickness == 1.0
    r = jam(cell, 5, seed=1, radius_ratios=[1.0, 1.0, 1.4, 1.4, 0.7])
    _check_jammed(r, cell)
    np.testing.assert_allclose(r.radii_mm / r.radii_mm[0], [1.0, 1.0, 1.4, 1.4, 0.7])


def test_same_seed_same_packing_and_seeds_are_per_trial():
    a = jam(CELL, 6, seed=trial_seed(5, 17))
    b = jam(CELL, 6, seed=trial_seed(5, 17))
    np.testing.assert_array_equal(a.positions_mm, b.positions_mm)
    c = jam(CELL, 6, seed=trial_seed(5, 18))
    assert not np.array_equal(a.positions_mm, c.positions_mm)


def test_fast_path_returns_the_plain_protocols_packings():
    """Trial by trial, the fast path (exact separation, Newton, secant) and the plain
    FIRE protocol end in the same packing (a slow version with 300 trials of 7 disks is
    in test_fast_path_matches_plain_on_hundreds_of_trials)."""
    plain = JammingParams(use_newton=False)
    same = 0
    n = 40
    for i in range(n):
        fast = jam(CELL, 5, seed=trial_seed(2, i))
        slow = jam(CELL, 5, seed=trial_seed(2, i), params=plain)
        assert fast.valid and slow.valid
        same += abs(fast.phi - slow.phi) < 1e-7 * slow.phi
    assert same >= n - 1


@pytest.mark.slow
def test_fast_path_matches_plain_on_hundreds_of_trials():
    plain = JammingParams(use_newton=False)
    n = 300
    agree = sum(abs(jam(CELL, 7, seed=trial_seed(4, i)).phi -
                    jam(CELL, 7, seed=trial_seed(4, i), params=plain).phi) < 1e-7
                for i in range(n))
    assert agree >= 0.97 * n


def test_rattlers_are_found_iteratively():
    # disk 2 touches only disk 1; disk 1 then has too few contacts as well
    pp = np.array([[0, 1], [1, 2]])
    pw = np.array([[0, 0], [0, 1], [0, 2], [1, 3]])
    np.testing.assert_array_equal(find_rattlers(3, pp, pw), [1, 2])


@pytest.mark.parametrize("kwargs", [{"initial_phi": 0.01}, {"target_pressure": -1.0},
                                    {"growth_step": float("nan")}, {"max_growth_steps": 0}])
def test_bad_jamming_parameters(kwargs):
    with pytest.raises(ParameterError):
        JammingParams(**kwargs)


def test_bad_disk_counts_and_ratios():
    with pytest.raises(ParameterError):
        jam(CELL, 0)
    with pytest.raises(ParameterError, match="radius_ratios"):
        jam(CELL, 3, radius_ratios=[1.0, -1.0, 1.0])
    with pytest.raises(ParameterError, match="3 disks"):
        jam(CELL, 3, radius_ratios=[1.0, 1.0])


def test_a_square_cell_jams_four_disks_on_the_square_lattice():
    """Four equal disks in a square of side L: the jammed packing is the square lattice,
    diameter L/2 and phi = pi/4. A chain of three disks across the square (each held by
    two contacts) reaches P_t too but carries no rigid backbone: it is rejected."""
    cell = Cell.from_vertices([[0, 0], [10, 0], [10, 10], [0, 10]])
    results = [jam(cell, 4, seed=s) for s in range(20)]
    valid = [r for r in results if r.valid]
    assert len(valid) >= 10
    for r in valid:
        assert r.phi == pytest.approx(np.pi / 4, rel=1e-6)
        np.testing.assert_allclose(2 * r.radii_mm, 5.0, rtol=1e-6)
    assert {r.reason for r in results if not r.valid} <= {"unstable"}


def test_bounded_work_is_reported_and_never_kept_as_jammed():
    starved = JammingParams(use_newton=False, max_relax_steps=5)
    r = jam(CELL, 6, seed=1, params=starved)
    assert not r.valid and r.reason == "no_convergence"
    short = JammingParams(max_growth_steps=3)
    r = jam(CELL, 6, seed=1, params=short)
    assert not r.valid and r.reason == "max_growth_steps"


def test_stored_enumeration_is_reproduced_trial_by_trial():
    """The committed unique 7-disk packings: each one's first trial, rerun from its
    seed, gives the same packing (positions to round-off)."""
    from importlib.resources import files

    from multiscale.dem.packing import read_packings
    from multiscale.dem.unique import same_configuration
    from multiscale.geometry.symmetry import polygon_symmetries

    stored = read_packings(str(files("multiscale") / "data" / "packings" / "N7" / "packings.json"))
    symmetries = polygon_symmetries(CELL.centerline)
    for p in stored[:3]:
        r = jam(CELL, 7, seed=trial_seed(0, p.first_trial))
        assert r.phi == pytest.approx(p.phi, rel=1e-12)
        assert same_configuration(r.to_packing(), p, symmetries)
