"""Rearrangement events and the compression/rearrangement strain split (paper Fig. 3e)."""

from types import SimpleNamespace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from multiscale.dem import Potential, contacts
from multiscale.errors import ParameterError
from multiscale.measure import (
    compression_fraction,
    find_rearrangements,
    mean_compression_fraction,
    network_of,
    split_strain,
)

F = frozenset

# a hand-built ramp: 6 steps, networks change at steps 2 and 4
NETWORKS = [
    (F({(0, 1)}), F({(0, 2)})),
    (F({(0, 1)}), F({(0, 2)})),
    (F({(0, 1), (1, 2)}), F({(0, 2)})),           # (1, 2) forms
    (F({(0, 1), (1, 2)}), F({(0, 2)})),
    (F({(1, 2)}), F({(0, 2), (1, 3)})),           # (0, 1) breaks, wall contact (1, 3) forms
    (F({(1, 2)}), F({(0, 2), (1, 3)})),
]
STRAINS = np.array([0.0, 0.01, 0.03, 0.035, 0.06, 0.062])
PRESSURES = np.arange(6.0)


def test_events_of_the_hand_built_ramp():
    events = find_rearrangements(NETWORKS)
    assert [e.step for e in events] == [2, 4]
    first, second = events
    assert first.formed_pp == {(1, 2)} and not first.broken_pp
    assert not first.formed_pw and not first.broken_pw
    assert second.broken_pp == {(0, 1)} and second.formed_pw == {(1, 3)}
    assert (second.n_broken, second.n_formed) == (1, 1)


def test_split_of_the_hand_built_ramp():
    split = split_strain(STRAINS, NETWORKS)
    np.testing.assert_array_equal(split.changed, [False, True, False, True, False])
    assert split.gamma_c == pytest.approx(0.01 + 0.005 + 0.002)
    assert split.gamma_r == pytest.approx(0.02 + 0.025)


def test_fraction_per_pressure_bin():
    # step mid-pressures 0.5, 1.5 | 2.5, 3.5, 4.5
    result = compression_fraction(PRESSURES, STRAINS, NETWORKS, [0.0, 2.0, 5.0])
    np.testing.assert_allclose(result.gamma_c, [0.01, 0.007])
    np.testing.assert_allclose(result.gamma_r, [0.02, 0.025])
    np.testing.assert_allclose(result.fraction, [1 / 3, 0.007 / 0.032])
    np.testing.assert_array_equal(result.n_events, [1, 1])
    np.testing.assert_array_equal(result.n_steps, [2, 3])


def test_a_bin_without_steps_has_no_fraction():
    result = compression_fraction(PRESSURES, STRAINS, NETWORKS, [0.0, 5.0, 9.0])
    assert np.isnan(result.fraction[1]) and result.n_steps[1] == 0
    assert result.to_dict()["fraction"][1] is None


def test_mean_over_ramps_averages_the_strains():
    one = compression_fraction(PRESSURES, STRAINS, NETWORKS, [0.0, 2.0, 5.0])
    still = [NETWORKS[0]] * 6  # no rearrangement at all
    two = compression_fraction(PRESSURES, STRAINS, still, [0.0, 2.0, 5.0])
    mean = mean_compression_fraction([one, two])
    np.testing.assert_allclose(mean.gamma_c, (one.gamma_c + two.gamma_c) / 2)
    np.testing.assert_allclose(mean.gamma_r, one.gamma_r / 2)
    np.testing.assert_allclose(mean.fraction, mean.gamma_c / (mean.gamma_c + mean.gamma_r))
    assert mean.n_ramps == 2
    np.testing.assert_array_equal(mean.n_events, [1, 1])
    with pytest.raises(ParameterError, match="same bins"):
        mean_compression_fraction(
            [one, compression_fraction(PRESSURES, STRAINS, still, [0.0, 5.0])])


@settings(max_examples=60, deadline=None)
@given(st.data())
def test_split_adds_up_to_the_strain_change(data):
    n = data.draw(st.integers(2, 30))
    labels = data.draw(st.lists(st.integers(0, 3), min_size=n, max_size=n))
    networks = [(F({(0, label)}), F()) for label in labels]
    strains = np.cumsum(data.draw(st.lists(st.floats(0, 1), min_size=n, max_size=n)))
    split = split_strain(strains, networks)
    assert split.gamma_c + split.gamma_r == pytest.approx(strains[-1] - strains[0], abs=1e-9)
    changes = sum(a != b for a, b in zip(labels, labels[1:], strict=False))
    assert len(find_rearrangements(networks)) == changes == split.changed.sum()
    binned = compression_fraction(np.arange(n, dtype=float), strains, networks,
                                  [0.0, n / 3, n - 1.0])
    assert binned.gamma_c.sum() + binned.gamma_r.sum() == pytest.approx(
        strains[-1] - strains[0], abs=1e-9)
    assert binned.n_events.sum() == changes


def test_force_threshold_drops_grazing_contacts():
    c = SimpleNamespace(pp_pairs=[[0, 1], [1, 2]], pp_forces=[1.0, 1e-12],
                        pw_pairs=[[0, 3]], pw_forces=[1e-13])
    assert network_of(c) == (F({(0, 1), (1, 2)}), F({(0, 3)}))
    assert network_of(c, min_force=1e-9) == (F({(0, 1)}), F())
    with pytest.raises(ParameterError, match="min_force"):
        network_of(c, min_force=-1.0)


def test_network_of_reads_the_dem_contact_list():
    listed = contacts([[0.0, 0.0], [1.9, 0.0], [10.0, 0.0]], [1.0, 1.0, 1.0], None, Potential())
    assert network_of(listed) == listed.network()


@pytest.mark.parametrize(
    "pressures, strains, networks, edges, match",
    [
        (PRESSURES, STRAINS[:-1], NETWORKS, [0, 5], "lengths"),
        (PRESSURES, STRAINS, NETWORKS[:-1], [0, 5], "lengths"),
        (PRESSURES, STRAINS, NETWORKS, [5, 0], "increasing"),
        (PRESSURES, STRAINS, NETWORKS[:-1] + [None], [0, 5], "network 5"),
        (PRESSURES[:1], STRAINS[:1], NETWORKS[:1], [0, 5], "at least 2"),
    ],
)
def test_bad_input_raises(pressures, strains, networks, edges, match):
    with pytest.raises(ParameterError, match=match):
        compression_fraction(pressures, strains, networks, edges)
