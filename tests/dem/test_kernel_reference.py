"""The compiled FIRE drivers reproduce, bit for bit, the outputs stored at commit 8ccc04c.

``data/kernel_reference.json`` was written by ``data/make_kernel_reference.py`` from
that commit, when the jamming, the single-cell relaxation and the ring each had a
FIRE loop of their own. Every number is compared with ``==``: the one loop that
replaced them must do the same floating-point operations in the same order.
"""

import json
from pathlib import Path

import numpy as np
import pytest

from multiscale.dem import FireParams, Potential, Walls, contacts, relax_disks, virial_stress
from multiscale.dem.jamming import JammingParams, jam, trial_seed
from multiscale.geometry import Ring

from .data import make_kernel_reference as make

REFERENCE = json.loads((Path(__file__).parent / "data" / "kernel_reference.json").read_text())
CELL = Ring().cell
JAMMING_PARAMS = {"newton": JammingParams(), "hertz": JammingParams(alpha=2.5),
                  "plain": JammingParams(use_newton=False)}


def _same(actual, expected):
    """Exact equality of numbers and nested lists of numbers (NaN never occurs here)."""
    actual = np.asarray(actual, dtype=float)
    expected = np.asarray(expected, dtype=float)
    assert actual.shape == expected.shape
    bad = np.flatnonzero(actual.ravel() != expected.ravel())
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
        _same(r.positions_mm, ref["positions_mm"])
        _same(r.radii_mm, ref["radii_mm"])
        assert (r.phi, r.pressure) == (ref["phi"], ref["pressure"])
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
    assert (r.n_steps, r.energy_nmm, r.max_force_n) == (ref["n_steps"], ref["energy_nmm"],
                                                        ref["max_force_n"])
    # the parts of 8ccc04c: bond, hinge, contact, pressure, cord, shear; the beams added
    # bending and wall contact, zero in the hinged-bar ring
    from multiscale.ring import _kernels as kern

    old = [kern.BOND, kern.HINGE, kern.CONTACT, kern.PRESSURE, kern.CORD, kern.SHEAR]
    _same(r.parts[old], ref["parts"])
    assert r.parts[kern.BENDING] == 0.0 and r.parts[kern.WALL] == 0.0
    _same(r.x, ref["x"])
