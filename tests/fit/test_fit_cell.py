"""The cell fit: round trip on a small version, caching, workers, targets, the command."""

import json
import math

import numpy as np
import pytest

from multiscale.cli import main
from multiscale.errors import ParameterError
from multiscale.fit import EvaluationSettings, FitSettings, PaperTargets, evaluate_points, fit_cell
from multiscale.fit.search import PHI_ROUNDING
from multiscale.parallel import ProcessExecutor, SerialExecutor

#: The small version: 3 and 4 disks (their densest packing is reached by most of 20
#: trials), a 3x3 grid over a printable box.
SMALL = EvaluationSettings(trials=20, chunk_size=10)
BOX = FitSettings(spacing_bounds=(0.28, 0.5), offset_bounds=(0.0, 8.0), grid=(3, 3),
                  max_refinements=20, branches=("wide",))
TRUTH = (0.4, 4.0, "wide")


class NoWork:
    """An executor that fails if asked to compute anything (everything must be cached)."""

    engine, workers = "serial", 1

    def map_unordered(self, fn, tasks):
        for _ in tasks:
            raise AssertionError("a cached evaluation was computed again")
        return iter(())


def small_targets(cache):
    probe = PaperTargets(particles=(3, 4), densest_phi=(0.5, 0.5))
    (truth,) = evaluate_points([TRUTH], probe, SMALL, cache, SerialExecutor())
    return PaperTargets(particles=(3, 4), densest_phi=tuple(d.best for d in truth.densest))


@pytest.fixture(scope="module")
def round_trip(tmp_path_factory):
    out = tmp_path_factory.mktemp("fit")
    targets = small_targets(out / "cache")
    return targets, out, fit_cell(targets, BOX, SMALL, out, SerialExecutor())


def test_round_trip_recovers_the_known_parameters(round_trip):
    """Targets computed from known joints: the fit finds those joints, to the resolution
    that its own residual and the Jacobian give (p - p_true = J^-1 r to first order)."""
    targets, _, result = round_trip
    best = result.best
    r = np.array(best.residuals)
    assert np.all(np.abs(r) < PHI_ROUNDING)  # below the paper's own rounding
    # the single-disk measures are met exactly by construction
    ring = best.shape.ring()
    assert ring.cell_free_area == pytest.approx(targets.free_area_mm2, rel=1e-8)
    assert ring.largest_disk_diameter == pytest.approx(targets.largest_disk_mm, rel=1e-8)
    error = np.array([best.joint_spacing, best.joint_offset]) - TRUTH[:2]
    predicted = np.linalg.solve(result.jacobian, r)
    scale = BOX.steps  # compare in grid steps
    assert np.linalg.norm(error / scale) <= 2.0 * np.linalg.norm(predicted / scale) + 1e-3


def test_uncertainty_is_the_rounding_through_the_jacobian(round_trip):
    _, _, result = round_trip
    jac = result.jacobian
    assert jac.shape == (2, 2) and np.all(np.isfinite(jac))
    expected = PHI_ROUNDING * np.sqrt(np.diag(np.linalg.inv(jac.T @ jac)))
    assert np.allclose(result.std, expected)


def test_results_are_written_and_a_rerun_computes_nothing(round_trip):
    targets, out, result = round_trip
    data = json.loads((out / "fit.json").read_text())
    assert data["best"]["residuals"] == list(result.best.residuals)
    assert len(json.loads((out / "evaluations.json").read_text())) == len(result.history)
    again = fit_cell(targets, BOX, SMALL, out, NoWork())
    assert again.best.residuals == result.best.residuals
    assert [e.objective for e in again.history] == [e.objective for e in result.history]


def test_the_number_of_workers_does_not_change_an_evaluation(tmp_path):
    targets = PaperTargets(particles=(4,), densest_phi=(0.6,))
    points = [(0.3, 1.0, "wide"), (0.45, 6.0, "deep")]
    serial = evaluate_points(points, targets, SMALL, tmp_path / "a", SerialExecutor())
    pool = ProcessExecutor(2)
    try:
        parallel = evaluate_points(points, targets, SMALL, tmp_path / "b", pool)
    finally:
        pool.close()
    for a, b in zip(serial, parallel, strict=True):
        assert a.densest[0].phi == b.densest[0].phi
        assert a.densest[0].counts == b.densest[0].counts


def test_an_unprintable_point_is_infeasible_not_an_error(tmp_path):
    targets = PaperTargets(particles=(3,), densest_phi=(0.6,))
    (e,) = evaluate_points([(0.2, 0.0, "wide")], targets, SMALL, tmp_path, NoWork())
    assert not e.feasible and "hinge" in e.reason and math.isinf(e.objective)


def test_free_area_is_the_least_squares_fit_of_the_single_disks():
    exact = PaperTargets(single_disk_phi=tuple(math.pi * d**2 / 4 / 2000.0
                                               for d in (44.0, 44.5, 45.0)))
    assert exact.free_area_mm2 == pytest.approx(2000.0, rel=1e-12)
    paper = PaperTargets()
    for d, phi in zip(paper.single_disk_mm, paper.single_disk_phi, strict=True):
        assert abs(math.pi * d**2 / 4 / paper.free_area_mm2 - phi) < 0.001


def test_detectable_fraction_is_the_miss_probability_inverted():
    s = EvaluationSettings(trials=1000)
    p = s.detectable_fraction(0.99)
    assert (1.0 - p) ** 1000 == pytest.approx(0.01, rel=1e-9)


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"particles": (6, 7), "densest_phi": (0.7,)}, "2 disk counts for 1"),
    ({"densest_phi": (0.7, 0.95)}, "must lie in"),
])
def test_bad_targets_raise(kwargs, match):
    with pytest.raises(ParameterError, match=match):
        PaperTargets(**kwargs)


@pytest.mark.parametrize(("argv", "match"), [
    (["--grid", "5by7"], "--grid must be NSxNO"),
    (["--spacing-bounds", "0.6,0.3"], "low < high"),
    (["--spacing-bounds", "0.2,1.5"], "must lie in"),
    (["--densest-phi", "0.7,x"], "--densest-phi must be"),
    (["--trials", "0"], "trials must be an integer >= 1"),
])
def test_the_command_refuses_bad_values_in_one_line(tmp_path, capsys, argv, match):
    assert main(["fit-cell", "--out", str(tmp_path / "o"), "--workers", "1", *argv]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("multiscale: error: ") and match in err
