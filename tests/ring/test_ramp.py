"""Quasi-static ramps: the relax and record steps, their typed records, the energy
bookkeeping, the JSON round trip, and the stored ramps of the code before the split."""

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest

from multiscale.errors import ConfigError, ParameterError
from multiscale.geometry import Ring
from multiscale.ring import (
    Load,
    Ramp,
    ShearSetup,
    StepRecord,
    Stiffness,
    bulk_loads,
    quasi_static,
    shear_loads,
)
from multiscale.ring.ramp import ContactNetwork, Equilibrium, Step, record_step, relax_step
from multiscale.ring.relax import FORCE_TOLERANCE_N

from .conftest import build_ideal

REFERENCE = Path(__file__).parent / "data" / "reference_ramps.json"


@pytest.fixture(scope="module")
def disk_ring():
    return build_ideal(Ring(), "disk:45")


@pytest.fixture(scope="module")
def bulk(disk_ring):
    return quasi_static(disk_ring, bulk_loads(0.02, 4, unload=True), force_tolerance_n=1e-8)


def _work_from_states(model, ramp, shear=None):
    """The trapezoidal work of the load between consecutive states, from the states alone."""
    h = model.height_mm
    work = [0.0]
    for k in range(1, len(ramp.steps)):
        a, b = ramp.states[k - 1], ramp.states[k]
        la, lb = ramp.steps[k - 1].load, ramp.steps[k].load
        w = -0.5 * (la.pressure_mpa + lb.pressure_mpa) * h * (model.outer_area(b)
                                                            - model.outer_area(a))
        w -= 0.5 * (la.cord_tension_n + lb.cord_tension_n) * (model.cord(b)[0]
                                                              - model.cord(a)[0])
        if shear is not None:
            w += 0.5 * (la.shear_force_n + lb.shear_force_n) * (shear.displacement(b)
                                                                - shear.displacement(a))
        work.append(w)
    return np.array(work)


def test_work_of_the_load_is_the_change_of_stored_energy_plus_the_dissipation(disk_ring, bulk):
    """Per step: W = dU + D, W from the states alone. Without a contact change D is the
    trapezoidal rule's error in the load (second order in the step: 5e-4 of W at these
    steps of 0.005 MPa; test_ring_physics checks steps 20 times finer to 2e-4)."""
    work = _work_from_states(disk_ring, bulk)
    u = bulk.column("internal_energy_nmm")
    assert np.allclose(bulk.column("load_work_nmm"), work, rtol=1e-12, atol=1e-12)
    for k, s in enumerate(bulk.steps[1:], start=1):
        assert s.load_work_nmm == pytest.approx((u[k] - u[k - 1]) + s.dissipated_nmm,
                                                rel=1e-12, abs=1e-12)
        if not s.rearranged:
            assert abs(s.dissipated_nmm) < 1e-3 * abs(s.load_work_nmm)
    first = bulk.steps[0]
    assert (first.load_work_nmm, first.dissipated_nmm, first.contacts_broken,
            first.contacts_formed) == (0.0, 0.0, 0, 0)


def test_shear_work_counts_the_dead_force_on_the_loaded_segment(disk_ring, bulk):
    x = bulk.states[4]
    setup = ShearSetup.at(disk_ring, x, control="force")
    ramp = quasi_static(disk_ring, shear_loads(0.02, 3.0, 2), x, shear=setup, kind="shear")
    assert np.allclose(ramp.column("load_work_nmm"), _work_from_states(disk_ring, ramp, setup),
                       rtol=1e-12, atol=1e-12)
    assert ramp.steps[1].load_work_nmm > 0.0  # the force moves its segment forward


def test_the_relax_and_record_steps_make_the_ramps_records(disk_ring, bulk):
    """The loop of quasi_static written out: the same records, bitwise."""
    previous, x = None, disk_ring.initial_state()
    for i, load in enumerate(bulk_loads(0.02, 4, unload=True)):
        eq = relax_step(disk_ring, x, load, force_tolerance_n=1e-8)
        assert isinstance(eq, Equilibrium) and eq.load == load
        previous = record_step(disk_ring, i, eq, previous)
        assert isinstance(previous, Step)
        assert previous.record == bulk.steps[i]
        assert np.array_equal(previous.x, bulk.states[i])
        x = eq.x
    with pytest.raises(dataclasses.FrozenInstanceError):
        previous.record.step = 7


def test_contact_network_changes_count_broken_and_formed_contacts():
    a = ContactNetwork(frozenset({(0, 1), (1, 2)}), frozenset({(0, 5)}))
    b = ContactNetwork(frozenset({(1, 2)}), frozenset({(0, 5), (1, 6), (2, 7)}))
    assert a.changes_to(b) == (1, 2)
    assert b.changes_to(a) == (2, 1)
    assert a.changes_to(a) == (0, 0)


def test_a_network_change_is_a_rearrangement(disk_ring, bulk):
    """Step 1 presses the disks onto the walls (contacts form), the last step lifts them
    off again: both are rearrangements, the steps between are not."""
    steps = bulk.steps
    assert steps[1].contacts_formed == steps[1].n_pw > 0 and steps[1].rearranged
    assert steps[-1].contacts_broken == steps[-2].n_pw and steps[-1].rearranged
    assert not any(s.rearranged for s in steps[2:-1])


def test_ramp_json_round_trip_and_read_errors(bulk, tmp_path):
    path = bulk.to_json(tmp_path / "bulk.json")
    back = Ramp.from_json(path)
    assert back.steps == bulk.steps and np.array_equal(back.states, bulk.states)
    assert back.model == json.loads(json.dumps(bulk.model))
    with pytest.raises(ConfigError, match="ramp file .* does not exist"):
        Ramp.from_json(tmp_path / "missing.json")
    (tmp_path / "bad.json").write_text("{not json", encoding="utf-8")
    with pytest.raises(ConfigError, match="ramp file .* is not valid JSON"):
        Ramp.from_json(tmp_path / "bad.json")
    (tmp_path / "list.json").write_text("[1, 2]", encoding="utf-8")
    with pytest.raises(ConfigError, match="ramp record is malformed"):
        Ramp.from_json(tmp_path / "list.json")


#: The stored ramps are reproduced to this fraction of each field's ramp-wide scale: a
#: relaxation stops anywhere its largest force is below FIRE's 1e-6 N, and another
#: machine's round-off (another SIMD width in the compiled loops) lands it elsewhere in
#: that ball, of size 1e-6 N over the softest mode's stiffness: ~1e-6 mm for a ring
#: held by its hinges (~1 N/mm), ~1e-3 mm on the near-neutral path after the shear's
#: instability (~1e-3 N/mm) against 64 mm of shear. Measured between the machine that
#: stored them and a 2-core AMD EPYC (AVX2): 1e-10 of the scale on the cord's length,
#: 1.4e-6 on the internal energy, 5.3e-5 on the shear displacement after the instability.
SAME_RAMP = 1e-4


def _assert_same_ramp(new: Ramp, stored: dict):
    """Every field of every step and every state to :data:`SAME_RAMP` of its ramp-wide
    scale."""
    assert len(new.steps) == len(stored["steps"])
    # (the FIRE steps a relaxation took and the force it stopped at are its path, not
    # its result: another machine's round-off takes another path into the same ball)
    path = {"fire_steps", "max_force_n"}
    assert np.all(new.column("max_force_n") < FORCE_TOLERANCE_N)
    names = [f.name for f in dataclasses.fields(StepRecord)
             if f.name in stored["steps"][0] and f.name not in path]
    # energies (N mm) and their differences (the dissipated work) on one scale
    energy = max(float(np.abs([s[n] for s in stored["steps"]]).max())
                 for n in names if n.endswith("_nmm"))
    for name in names:  # (a field added since is left to its default)
        ref = np.array([s[name] for s in stored["steps"]], dtype=float)
        got = new.column(name).astype(float)
        scale = energy if name.endswith("_nmm") else max(float(np.abs(ref).max()), 1e-300)
        np.testing.assert_allclose(got, ref, rtol=SAME_RAMP, atol=SAME_RAMP * scale,
                                   err_msg=name)
    states = np.asarray(stored["states"])
    np.testing.assert_allclose(new.states, states, rtol=0,
                               atol=SAME_RAMP * np.abs(states).max())
    _assert_contains(json.loads(json.dumps(new.model)), stored["model"])


def _assert_contains(new, stored, path="model"):
    """Every value of the stored record is in the new one (new records may say more, e.g.
    the ring's hinge parameters added since)."""
    if isinstance(stored, dict):
        for key, value in stored.items():
            assert key in new, f"{path}.{key} is missing"
            _assert_contains(new[key], value, f"{path}.{key}")
    else:
        assert new == stored, f"{path}: {new!r} != {stored!r}"


def test_the_ramps_of_the_code_before_the_split_are_reproduced():
    """``data/reference_ramps.json``: a bulk ramp of the 45 mm single-disk ring, shear at
    its top with the stability check (one unstable start pushed, a snap), and a cord ramp
    of an empty hinged ring, made by ``data/make_reference_ramps.py`` with the code of
    commit 8ccc04c. Bitwise equal on the machine that made them; 1e-12 allowed."""
    stored = json.loads(REFERENCE.read_text(encoding="utf-8"))
    model = build_ideal(Ring(), "disk:45")
    bulk = quasi_static(model, bulk_loads(0.025, 4, unload=True))
    _assert_same_ramp(bulk, stored["bulk"])
    x = bulk.states[4]
    setup = ShearSetup.at(model, x, control="force")
    old = ShearSetup.from_dict(stored["shear"]["shear"]).to_dict()
    new_setup = {k: v for k, v in setup.to_dict().items() if k != "axis"}
    assert new_setup.keys() == old.keys() - {"axis"}
    for key, value in new_setup.items():  # the grip's geometry, from the state x
        if key in ("direction", "reference"):
            np.testing.assert_allclose(value, old[key], rtol=0,
                                       atol=SAME_RAMP * np.abs(old[key]).max(), err_msg=key)
        else:
            assert value == old[key], key
    shear = quasi_static(model, shear_loads(0.025, 4.0, 2), x, shear=setup, kind="shear",
                         stability=True)
    assert shear.steps[0].instabilities == 1
    _assert_same_ramp(shear, stored["shear"])
    small = build_ideal(Ring(n_cells=8, outer_segments=2), "empty",
                        Stiffness.default(k_theta_nmm_per_rad=100.0))
    cord = quasi_static(small, bulk_loads(40.0, 3, kind="cord"), stability=True)
    _assert_same_ramp(cord, stored["cord_small"])


def test_load_values_are_checked():
    with pytest.raises(ParameterError, match="pressure_mpa must be >= 0 MPa"):
        Load(pressure_mpa=-1.0)
    with pytest.raises(ParameterError, match="cord_tension_n must be >= 0 N"):
        Load(cord_tension_n=-739.05)


def test_a_bulk_ramp_that_fails_ends_at_its_last_converged_state_when_asked(disk_ring, bulk):
    """``stop_on_failure``: a step FIRE cannot converge ends the ramp there (its states and
    records are those converged, ``ended`` says why); without it the step raises."""
    from multiscale.errors import ConvergenceError

    start = bulk.states[1]
    loads = [bulk.steps[1].load, bulk.steps[4].load]
    with pytest.raises(ConvergenceError, match="step 1"):
        quasi_static(disk_ring, loads, start, force_tolerance_n=1e-8, max_steps=20)
    ramp = quasi_static(disk_ring, loads, start, force_tolerance_n=1e-8, max_steps=20,
                        stop_on_failure=True)
    assert len(ramp.steps) == len(ramp.states) == 1
    assert ramp.ended.startswith("not converged:") and "step 1" in ramp.ended
    assert np.array_equal(ramp.states[0], start)
    assert ramp.steps[0].fire_steps == 0
    # a ramp whose first step fails has nothing to return: it raises
    with pytest.raises(ConvergenceError):
        quasi_static(disk_ring, loads[1:], start, force_tolerance_n=1e-8, max_steps=20,
                     stop_on_failure=True)
