"""Rigidity matrix of a pin-jointed bar network and its zero modes (Maxwell counting).

For bonds ``b = (i, j)`` with unit vector ``e_b`` from node i to node j, the
rigidity matrix ``R`` maps node displacements ``u`` (flattened ``x0, y0, x1, ...``)
to bond extensions, ``(R u)_b = e_b . (u_j - u_i)``. Zero modes are the null
space of ``R``: ``2 N - rank R`` of them, of which 3 are rigid-body motions in 2D.
Maxwell's rule ``2 N - N_b`` counts them exactly when there are no states of
self-stress (``rank R = N_b``).
"""

from __future__ import annotations

import numpy as np

__all__ = ["rigidity_matrix", "zero_mode_count"]


def rigidity_matrix(nodes: np.ndarray, bonds: np.ndarray) -> np.ndarray:
    """The rigidity matrix.

    Parameters
    ----------
    nodes : (N, 2) array
    bonds : (B, 2) int array

    Returns
    -------
    (B, 2 N) array
    """
    nodes = np.asarray(nodes, dtype=float)
    bonds = np.asarray(bonds)
    d = nodes[bonds[:, 1]] - nodes[bonds[:, 0]]
    e = d / np.linalg.norm(d, axis=1, keepdims=True)
    r = np.zeros((len(bonds), 2 * len(nodes)))
    rows = np.arange(len(bonds))
    for axis in (0, 1):
        r[rows, 2 * bonds[:, 0] + axis] = -e[:, axis]
        r[rows, 2 * bonds[:, 1] + axis] = e[:, axis]
    return r


def zero_mode_count(matrix: np.ndarray) -> int:
    """``columns - rank`` of a rigidity matrix, the rank from its singular values.

    The threshold is numpy's default, ``s_max * max(shape) * eps``.
    """
    return int(matrix.shape[1] - np.linalg.matrix_rank(matrix))
