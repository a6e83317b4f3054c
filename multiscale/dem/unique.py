"""Grouping jammed packings into unique configurations.

Two packings of the same cell are the same configuration when a symmetry of
the cell (identity, mirror, rotations of a regular cell) and a relabelling of
the disks map one onto the other: the load-bearing (non-rattler) disks of equal
radius coincide within ``position_tolerance`` (in units of the mean diameter
sigma) and the contact networks coincide (disk pairs, and disk-wall contacts
with the walls mapped by the symmetry). Rattlers are free in their cages, so
only their number is compared.

Why ``1e-4 sigma``: repeated jammings into one configuration end at the same
``P_t`` within ``1e-4`` relative, so their load-bearing disks agree to about
``1e-7 sigma`` (the overlap at ``P_t``); distinct configurations of the default
cell differ by at least ``1e-2 sigma``. The tolerance sits far from both.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from scipy.optimize import linear_sum_assignment

from multiscale.dem.packing import Packing
from multiscale.geometry.symmetry import Symmetry

__all__ = ["UniquePackings", "same_configuration"]

POSITION_TOLERANCE = 1e-4


def _network(p: Packing, keep: np.ndarray):
    keep_set = set(keep.tolist())
    pp = {tuple(sorted(c)) for c in p.pp_contacts.tolist() if c[0] in keep_set and
          c[1] in keep_set}
    pw = {tuple(c) for c in p.pw_contacts.tolist() if c[0] in keep_set}
    return pp, pw


def same_configuration(a: Packing, b: Packing, symmetries: Sequence[Symmetry],
                       position_tolerance: float = POSITION_TOLERANCE) -> bool:
    """Whether ``a`` and ``b`` are one configuration up to a cell symmetry and relabelling."""
    if a.n_disks != b.n_disks or len(a.rattlers) != len(b.rattlers):
        return False
    keep_a = np.setdiff1d(np.arange(a.n_disks), a.rattlers)
    keep_b = np.setdiff1d(np.arange(b.n_disks), b.rattlers)
    pp_a, pw_a = _network(a, keep_a)
    pp_b, pw_b = _network(b, keep_b)
    if len(pp_a) != len(pp_b) or len(pw_a) != len(pw_b):
        return False
    sigma = 2.0 * float(np.mean(b.radii_mm))
    tol = position_tolerance * sigma
    for sym in symmetries:
        xa = sym.apply(a.positions_mm[keep_a])
        xb = b.positions_mm[keep_b]
        cost = np.linalg.norm(xa[:, None, :] - xb[None, :, :], axis=2)
        cost = cost + 1e6 * sigma * (np.abs(a.radii_mm[keep_a][:, None] -
                                            b.radii_mm[keep_b][None, :]) > 1e-9 * sigma)
        rows, cols = linear_sum_assignment(cost)
        if cost[rows, cols].max(initial=0.0) > tol:
            continue
        relabel = dict(zip(keep_a[rows].tolist(), keep_b[cols].tolist(), strict=True))
        pp_mapped = {tuple(sorted((relabel[j], relabel[k]))) for j, k in pp_a}
        pw_mapped = {(relabel[j], int(sym.edge_map[w])) for j, w in pw_a}
        if pp_mapped == pp_b and pw_mapped == pw_b:
            return True
    return False


class UniquePackings:
    """Accumulates packings into unique configurations (in the order they are added).

    The representative of a configuration is the first packing added to it;
    add packings in trial order for a result that does not depend on how the
    trials were scheduled.
    """

    def __init__(self, symmetries: Sequence[Symmetry],
                 position_tolerance: float = POSITION_TOLERANCE):
        self.symmetries = tuple(symmetries)
        self.position_tolerance = position_tolerance
        self.representatives: list[Packing] = []
        self.counts: list[int] = []

    def add(self, packing: Packing, count: int | None = None) -> int:
        """Add a packing (``count`` trials of it); returns its configuration's index."""
        count = packing.count if count is None else count
        for i, rep in enumerate(self.representatives):
            if abs(rep.phi - packing.phi) > 1e-6 * rep.phi:
                continue
            if same_configuration(packing, rep, self.symmetries, self.position_tolerance):
                self.counts[i] += count
                return i
        self.representatives.append(packing)
        self.counts.append(count)
        return len(self.representatives) - 1

    def __len__(self) -> int:
        return len(self.representatives)

    def sorted(self) -> list[Packing]:
        """The configurations densest first (ties by first trial), each with its count."""
        items = [rep.with_count(c) for rep, c in zip(self.representatives, self.counts,
                                                        strict=True)]
        return sorted(items, key=lambda p: (-p.phi, p.first_trial if p.first_trial is not None
                                            else -1))
