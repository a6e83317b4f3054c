r"""Area of the inner cavity and the area strain (DESIGN.md section 4; paper, "Bulk modulus").

The cavity is the polygon of the ring's inner wall nodes (wall centre-lines, in
loop order). The area strain is

.. math:: \gamma_{area} = \frac{A^0 - A'}{A^0},

positive when the cavity shrinks (Pashine et al. 2023, section "Bulk modulus").
Using the centre-line polygon instead of the wall faces changes :math:`A^0` and
:math:`A'` by nearly the same amount (the wall's half thickness times the
perimeter), so the strain differs from the face-based one only at relative order
``t / r_in`` (about 1% for the default ring).
"""

from __future__ import annotations

import logging

import numpy as np

from multiscale.errors import ParameterError
from multiscale.geometry import polygon_area
from multiscale.measure._checks import finite_array, positive_scalar

__all__ = ["area_strain", "cavity_area"]

logger = logging.getLogger(__name__)


def cavity_area(nodes, loop=None) -> float | np.ndarray:
    """Area enclosed by a loop of nodes (shoelace formula), mm².

    Parameters
    ----------
    nodes : (V, 2) or (S, V, 2) array
        Node positions, mm; a stack of ``S`` configurations (e.g. the load steps
        of a ramp) gives one area per configuration.
    loop : (L,) int array, optional
        Indices of the cavity's nodes in loop order, e.g. ``range(ring.n_cells)``
        for the inner nodes of a :class:`multiscale.geometry.Ring`; all nodes in
        their order by default.

    Returns
    -------
    float or (S,) array
        Area, mm², independent of the loop's orientation (the absolute value of
        the signed area of :func:`multiscale.geometry.polygon_area`).

    Raises
    ------
    ParameterError
        Non-finite positions, fewer than 3 nodes in the loop, an index outside
        the nodes, or a loop of zero area.
    """
    nodes = finite_array("node positions", nodes, ndim=None)
    if nodes.ndim not in (2, 3) or nodes.shape[-1] != 2:
        raise ParameterError(f"node positions must have shape (V, 2) or (S, V, 2), "
                             f"got {nodes.shape}")
    if loop is not None:
        loop = np.asarray(loop, dtype=np.int64).reshape(-1)
        n = nodes.shape[-2]
        if loop.size and (loop.min() < -n or loop.max() >= n):
            raise ParameterError(
                f"cavity loop refers to nodes outside 0..{n - 1}: {loop.min()}..{loop.max()}"
            )
        nodes = nodes[..., loop, :]
    if nodes.shape[-2] < 3:
        raise ParameterError(f"a cavity needs at least 3 nodes, got {nodes.shape[-2]}")
    stack = nodes.reshape(-1, *nodes.shape[-2:])
    areas = np.abs([polygon_area(v) for v in stack])
    if np.any(areas == 0.0):
        raise ParameterError(
            f"cavity loop encloses zero area (configuration {int(np.argmin(areas))}); "
            "give the nodes of a closed loop in order"
        )
    return float(areas[0]) if nodes.ndim == 2 else areas


def area_strain(a0, a) -> float | np.ndarray:
    """Area strain :math:`(A^0 - A)/A^0`, positive when the area shrinks.

    Parameters
    ----------
    a0 : float
        Reference area, mm² (> 0).
    a : float or (S,) array
        Current area(s), mm².

    Returns
    -------
    float or array of the shape of ``a``
        Dimensionless strain.
    """
    a0 = positive_scalar("reference area a0", a0, "mm^2")
    a_arr = finite_array("area a", a, ndim=None)
    strain = (a0 - a_arr) / a0
    return float(strain) if strain.ndim == 0 else strain
