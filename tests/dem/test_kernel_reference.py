"""The compiled FIRE drivers reproduce the outputs stored at commit 8ccc04c.

``data/kernel_reference.json`` was written by ``data/make_kernel_reference.py`` from
that commit, when the jamming, the single-cell relaxation and the ring each had a
FIRE loop of their own. On the machine that stored them every number was equal with
``==`` (the one loop that replaced them does the same floating-point operations in the
same order). Another processor rounds some operations otherwise (a 2-core AMD EPYC,
AVX2: the Hertz jamming's positions in their last bit, 1.4e-14 mm; the ring's FIRE
takes other paths, 413 steps against 457, into the same minimum), so the numbers are
compared to the round-off of each computation: the jamming's to 1e-12 (its positions
are ~40 mm), the ring's by its energy to 1e-10 relative (measured 3.8e-12) and its
parts to 1e-5 of it, its state to 1e-2 mm where the ring is held by its walls and
hinges (measured 9e-4 mm) and not at all when it is sheared at a fixed force (a valley
of the energy: the same energy to 4e-12 with nodes 0.32 mm apart). The counts of steps
are compared only where the machine rounds alike (the jamming's; the ring's FIRE is
checked to stop below its tolerance).
"""

import json
from pathlib import Path

import numpy as np
import pytest

from multiscale.dem import FireParams, Potential, Walls, contacts, relax_disks, virial_stress
from multiscale.dem.jamming import JammingParams, jam, trial_seed
from multiscale.geometry import Ring
from multiscale.ring.relax import FORCE_TOLERANCE_N

from .data import make_kernel_reference as make

REFERENCE = json.loads((Path(__file__).parent / "data" / "kernel_reference.json").read_text())
CELL = Ring().cell
JAMMING_PARAMS = {"newton": JammingParams(), "hertz": JammingParams(alpha=2.5),
                  "plain": JammingParams(use_newton=False)}


def _same(actual, expected, atol=0.0):
    """Equality of numbers and nested lists of numbers to ``atol`` (0: exact; NaN never
    occurs here)."""
    actual = np.asarray(actual, dtype=float)
    expected = np.asarray(expected, dtype=float)
    assert actual.shape == expected.shape
    bad = np.flatnonzero(np.abs(actual.ravel() - expected.ravel()) > atol)
    assert bad.size == 0, (f"{bad.size} of {actual.size} values differ, largest relative "
                           f"difference {np.max(np.abs(actual - expected) / np.abs(expected)):.3g}")


@pytest.mark.parametrize("case", ["newton", "hertz", "plain"])
def test_jamming_trials_are_bitwise_the_stored_ones(case):
    stored = [c for c in REFERENCE["jamming"] if c["case"] == case]
    assert stored
    for ref in stored:
        r = jam(CELL, ref["n_disks"], seed=trial_seed(0, ref["trial"]),
                params=JAMMING_PARAMS[case], trial=ref["trial"])
        assert r.reason == ref["reason"]
        _same(r.positions_mm, ref["positions_mm"], atol=1e-12)
        _same(r.radii_mm, ref["radii_mm"], atol=1e-12)
        assert r.phi == pytest.approx(ref["phi"], rel=1e-12)
        assert r.pressure == pytest.approx(ref["pressure"], rel=1e-10)
        assert (r.growth_steps, r.fire_steps, r.newton_iterations) == (
            ref["growth_steps"], ref["fire_steps"], ref["newton_iterations"])


@pytest.mark.parametrize("index", range(len(make.RELAX_CASES)))
def test_single_cell_relaxations_are_bitwise_the_stored_ones(index):
    ref = REFERENCE["relax"][index]
    n, seed, alpha, max_steps = make.RELAX_CASES[index]
    assert (n, seed, alpha, max_steps) == (ref["n_disks"], ref["seed"], ref["alpha"],
                                           ref["max_steps"])
    pos, radii = make.relax_start(n, seed)
    walls = Walls.of_cell(CELL)
    pot = Potential(eps_pp=1.5, eps_pb=0.7, alpha=alpha)
    r = relax_disks(pos, radii, walls, pot, FireParams(), force_tolerance=1e-12,
                    max_steps=max_steps)
    assert (r.reason, r.n_steps, r.energy, r.max_force) == (
        ref["reason"], ref["n_steps"], ref["energy"], ref["max_force"])
    _same(r.positions, ref["positions"])
    _same(r.forces, ref["forces"])
    _same(virial_stress(contacts(r.positions, radii, walls, pot), CELL.free_area).tensor,
          ref["stress"])


def test_the_python_driver_is_bitwise_the_stored_one():
    ref = REFERENCE["minimize"]
    r = make.minimize_case()
    assert (r["reason"], r["n_steps"], r["energy"], r["max_force"]) == (
        ref["reason"], ref["n_steps"], ref["energy"], ref["max_force"])
    _same(r["positions"], ref["positions"])


@pytest.mark.parametrize("index", range(len(make.RING_CASES)))
def test_ring_relaxations_are_bitwise_the_stored_ones(index):
    ref = REFERENCE["ring"][index]
    fill, kind, value, chunk = make.RING_CASES[index]
    assert (fill, kind, value, chunk) == (ref["fill"], ref["kind"], ref["value"], ref["chunk"])
    model = make.ring_model(fill)
    r = model.relax(model.initial_state(), make.ring_load(model, kind, value), chunk=chunk)
    assert r.max_force_n < FORCE_TOLERANCE_N and ref["max_force_n"] < FORCE_TOLERANCE_N
    assert r.energy_nmm == pytest.approx(ref["energy_nmm"], rel=1e-10)
    # the parts of 8ccc04c: bond, hinge, contact, pressure, cord, shear; the beams added
    # bending and wall contact, zero in the hinged-bar ring
    from multiscale.ring import _kernels as kern

    old = [kern.BOND, kern.HINGE, kern.CONTACT, kern.PRESSURE, kern.CORD, kern.SHEAR]
    _same(r.parts[old], ref["parts"], atol=1e-5 * abs(ref["energy_nmm"]))
    assert r.parts[kern.BENDING] == 0.0 and r.parts[kern.WALL] == 0.0
    if kind != "shear":
        _same(r.x, ref["x"], atol=1e-2)
