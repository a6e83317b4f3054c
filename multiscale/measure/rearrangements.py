r"""Rearrangements along a load ramp and the compression/rearrangement strain split.

A *rearrangement event* is a load step at which the contact network changes: a
disk-disk or disk-wall contact breaks or forms (paper, "Bulk modulus", Fig. 3a).
The strain of a ramp is split by steps (paper Fig. 3d-e):

- compression strain :math:`\gamma_C`: the strain increments of the steps whose
  network is the one of the step before (the disks only compress);
- rearrangement strain :math:`\gamma_R`: the increments of the steps where it
  changed.

Per pressure bin, :func:`compression_fraction` reports
:math:`\langle\gamma_C\rangle / (\langle\gamma_C\rangle + \langle\gamma_R\rangle)`, the
averages over ramps as in the paper's Fig. 3e. Increments keep their sign (a
step that lets the cavity re-open counts negatively), so that the two parts add
up to the strain change of the bin.

A network is a pair of frozensets, ``(disk-disk pairs (j, k), disk-wall pairs
(disk, wall))``, as :meth:`multiscale.dem.Contacts.network` returns; contacts
below a force threshold can be dropped with :func:`network_of`.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from multiscale._validate import finite_number
from multiscale.errors import ParameterError
from multiscale.measure._checks import finite_array, same_length

__all__ = [
    "CompressionFraction",
    "Rearrangement",
    "StrainSplit",
    "compression_fraction",
    "find_rearrangements",
    "mean_compression_fraction",
    "network_of",
    "split_strain",
]

logger = logging.getLogger(__name__)

Network = tuple[frozenset, frozenset]


def network_of(contacts, min_force: float = 0.0) -> Network:
    """The contact network of a contact list, without contacts weaker than ``min_force``.

    A threshold keeps contacts that only graze (forces at the level of the
    minimiser's residual) from flickering in and out and counting as
    rearrangements. A contact whose force crosses the threshold between two
    steps still counts as broken or formed; choose it well below the typical
    contact force of the ramp.

    Parameters
    ----------
    contacts : object with ``pp_pairs`` (P, 2), ``pp_forces`` (P,), ``pw_pairs``
        (Q, 2) and ``pw_forces`` (Q,), e.g. :class:`multiscale.dem.Contacts`.
    min_force : float
        Keep contacts with force ``>= min_force`` (N in the ring model); 0 keeps all.

    Returns
    -------
    (frozenset, frozenset)
        Disk-disk pairs ``(j, k)`` and disk-wall pairs ``(disk, wall)``.
    """
    min_force = finite_number("min_force", min_force)
    if min_force < 0.0:
        raise ParameterError(f"min_force must be >= 0, got {min_force!r}")

    def kept(pairs, forces):
        pairs = np.asarray(pairs, dtype=np.int64).reshape(-1, 2)
        forces = np.asarray(forces, dtype=float).reshape(-1)
        if len(forces) != len(pairs):
            raise ParameterError(f"{len(pairs)} contacts but {len(forces)} forces")
        return frozenset(map(tuple, pairs[forces >= min_force].tolist()))

    return (kept(contacts.pp_pairs, contacts.pp_forces),
            kept(contacts.pw_pairs, contacts.pw_forces))


def _networks(networks) -> list[Network]:
    out = []
    for i, net in enumerate(networks):
        try:
            pp, pw = net
            out.append((frozenset(map(tuple, pp)), frozenset(map(tuple, pw))))
        except (TypeError, ValueError) as exc:
            raise ParameterError(
                f"network {i} must be a pair (disk-disk pairs, disk-wall pairs) of sets of "
                f"index pairs, got {net!r}"
            ) from exc
    return out


@dataclass(frozen=True)
class Rearrangement:
    """Contacts that broke and formed between step ``step - 1`` and step ``step``.

    Attributes
    ----------
    step : int
        Index of the load step (>= 1) whose network differs from the one before.
    broken_pp, formed_pp : frozenset of (int, int)
        Disk-disk contacts lost and gained.
    broken_pw, formed_pw : frozenset of (int, int)
        Disk-wall contacts lost and gained.
    """

    step: int
    broken_pp: frozenset
    formed_pp: frozenset
    broken_pw: frozenset
    formed_pw: frozenset

    @property
    def n_broken(self) -> int:
        return len(self.broken_pp) + len(self.broken_pw)

    @property
    def n_formed(self) -> int:
        return len(self.formed_pp) + len(self.formed_pw)


def find_rearrangements(networks: Sequence[Network]) -> tuple[Rearrangement, ...]:
    """The steps of a ramp at which contacts break or form.

    Parameters
    ----------
    networks : sequence of (frozenset, frozenset)
        Contact network of each load step, in order.

    Returns
    -------
    tuple of Rearrangement
        One per step whose network differs from the previous one, in order.
    """
    nets = _networks(networks)
    events = []
    for k in range(1, len(nets)):
        (pp0, pw0), (pp1, pw1) = nets[k - 1], nets[k]
        if pp0 != pp1 or pw0 != pw1:
            events.append(Rearrangement(k, pp0 - pp1, pp1 - pp0, pw0 - pw1, pw1 - pw0))
    logger.debug("%d rearrangements in %d steps", len(events), max(len(nets) - 1, 0))
    return tuple(events)


@dataclass(frozen=True, eq=False)
class StrainSplit:
    """Strain increments of a ramp split into compression and rearrangement.

    Attributes
    ----------
    increments : (n - 1,) array
        ``strain[k] - strain[k - 1]`` for steps ``k = 1 .. n - 1``.
    changed : (n - 1,) bool array
        Whether the network of step ``k`` differs from that of step ``k - 1``.
    gamma_c, gamma_r : float
        Sums of the increments of unchanged and of changed steps.
    """

    increments: np.ndarray
    changed: np.ndarray
    gamma_c: float
    gamma_r: float


def split_strain(strains, networks: Sequence[Network]) -> StrainSplit:
    """Split a ramp's strain into compression :math:`\\gamma_C` and rearrangement :math:`\\gamma_R`.

    Parameters
    ----------
    strains : (n,) array
        Strain (e.g. area strain) of each step.
    networks : sequence of n networks
    """
    strain = finite_array("strains", strains, min_size=2)
    nets = _networks(networks)
    same_length(strains=strain, networks=nets)
    changed = np.zeros(len(nets) - 1, dtype=bool)
    for event in find_rearrangements(nets):
        changed[event.step - 1] = True
    inc = np.diff(strain)
    return StrainSplit(inc, changed, float(inc[~changed].sum()), float(inc[changed].sum()))


@dataclass(frozen=True, eq=False)
class CompressionFraction:
    """Compression share of the strain per pressure bin (paper Fig. 3e).

    Attributes
    ----------
    bin_edges : (m + 1,) array
        Pressure bin edges (unit of the pressures given).
    fraction : (m,) array
        :math:`\\langle\\gamma_C\\rangle / (\\langle\\gamma_C\\rangle + \\langle\\gamma_R\\rangle)`;
        NaN in a bin without strain change.
    gamma_c, gamma_r : (m,) arrays
        Compression and rearrangement strain per bin, averaged over ramps.
    n_events : (m,) int array
        Rearrangement events per bin (total over ramps).
    n_steps : (m,) int array
        Load steps per bin (total over ramps).
    n_ramps : int
        Number of ramps averaged.
    """

    bin_edges: np.ndarray
    fraction: np.ndarray
    gamma_c: np.ndarray
    gamma_r: np.ndarray
    n_events: np.ndarray
    n_steps: np.ndarray
    n_ramps: int = 1

    def to_dict(self) -> dict:
        return {"bin_edges": self.bin_edges.tolist(),
                "fraction": [None if math.isnan(f) else f for f in self.fraction.tolist()],
                "gamma_c": self.gamma_c.tolist(), "gamma_r": self.gamma_r.tolist(),
                "n_events": self.n_events.tolist(), "n_steps": self.n_steps.tolist(),
                "n_ramps": self.n_ramps}


def _fraction(gamma_c: np.ndarray, gamma_r: np.ndarray) -> np.ndarray:
    total = gamma_c + gamma_r
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(total != 0.0, gamma_c / np.where(total != 0.0, total, 1.0), np.nan)


def compression_fraction(pressures, strains, networks: Sequence[Network],
                         bin_edges) -> CompressionFraction:
    """Compression fraction of the strain per pressure bin for one ramp.

    Step ``k`` (from step ``k - 1`` to ``k``) is assigned to the bin holding its
    mid-pressure ``(p[k - 1] + p[k]) / 2``; bins are half-open ``[lo, hi)``
    except the last, which is closed (as in ``numpy.histogram``); steps outside
    all bins are left out.

    Parameters
    ----------
    pressures : (n,) array
        Pressure of each step (MPa, or normalised by E).
    strains : (n,) array
        Strain of each step (the area strain for the paper's Fig. 3e).
    networks : sequence of n networks
    bin_edges : (m + 1,) array
        Strictly increasing pressure bin edges.

    Returns
    -------
    CompressionFraction
    """
    p = finite_array("pressures", pressures, min_size=2)
    edges = finite_array("bin_edges", bin_edges, min_size=2)
    if np.any(np.diff(edges) <= 0.0):
        raise ParameterError(f"bin_edges must be strictly increasing, got {edges.tolist()}")
    strain = finite_array("strains", strains, min_size=2)
    same_length(pressures=p, strains=strain)
    split = split_strain(strain, networks)
    mid = 0.5 * (p[1:] + p[:-1])
    which = np.searchsorted(edges, mid, side="right") - 1
    which[mid == edges[-1]] = len(edges) - 2
    inside = (which >= 0) & (which < len(edges) - 1)
    m = len(edges) - 1
    inc, changed, w = split.increments[inside], split.changed[inside], which[inside]
    gamma_c = np.bincount(w, weights=np.where(changed, 0.0, inc), minlength=m)
    gamma_r = np.bincount(w, weights=np.where(changed, inc, 0.0), minlength=m)
    n_events = np.bincount(w, weights=changed, minlength=m).astype(np.int64)
    n_steps = np.bincount(w, minlength=m).astype(np.int64)
    return CompressionFraction(edges, _fraction(gamma_c, gamma_r), gamma_c, gamma_r,
                               n_events, n_steps, 1)


def mean_compression_fraction(results: Sequence[CompressionFraction]) -> CompressionFraction:
    """Average several ramps' results on the same bins (the paper averages 10 experiments).

    ``gamma_c`` and ``gamma_r`` are averaged (weighted by each result's
    ``n_ramps``), the fraction is recomputed from the averages, counts are summed.
    """
    results = list(results)
    if not results:
        raise ParameterError("mean_compression_fraction needs at least one result, got none")
    edges = results[0].bin_edges
    for i, r in enumerate(results[1:], start=1):
        if r.bin_edges.shape != edges.shape or not np.array_equal(r.bin_edges, edges):
            raise ParameterError(
                f"result {i} has bin edges {r.bin_edges.tolist()}, result 0 {edges.tolist()}; "
                "average only results on the same bins"
            )
    weights = np.array([r.n_ramps for r in results], dtype=float)
    n_ramps = int(weights.sum())
    gamma_c = sum(w * r.gamma_c for w, r in zip(weights, results, strict=True)) / n_ramps
    gamma_r = sum(w * r.gamma_r for w, r in zip(weights, results, strict=True)) / n_ramps
    return CompressionFraction(
        edges, _fraction(gamma_c, gamma_r), gamma_c, gamma_r,
        sum(r.n_events for r in results), sum(r.n_steps for r in results), n_ramps,
    )
