"""Symmetries of a convex polygon: the isometries that map it onto itself.

Used to count packings that are mirror images (or rotations) of one another once.
Every isometry of a polygon fixes its centroid and permutes its vertices; it is
found by trying the maps that send vertex 0 to vertex j, with or without a
reflection, and keeping those that map the whole vertex set onto itself.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from multiscale.geometry.polygon import ConvexPolygon

__all__ = ["Symmetry", "polygon_symmetries"]


@dataclass(frozen=True, eq=False)
class Symmetry:
    """``x -> matrix @ (x - centre) + centre``, with the vertex and edge maps it induces.

    Attributes
    ----------
    matrix : (2, 2) array
        Orthogonal; determinant -1 for a reflection.
    centre : (2,) array
    vertex_map : (V,) int array
        Vertex i goes to vertex ``vertex_map[i]``.
    edge_map : (V,) int array
        Edge i (from vertex i to i + 1) goes to edge ``edge_map[i]``.
    """

    matrix: np.ndarray
    centre: np.ndarray
    vertex_map: np.ndarray
    edge_map: np.ndarray

    @property
    def is_reflection(self) -> bool:
        return bool(np.linalg.det(self.matrix) < 0)

    def apply(self, points: np.ndarray) -> np.ndarray:
        """Image of points (..., 2)."""
        return (np.asarray(points) - self.centre) @ self.matrix.T + self.centre


def _edge_map(vertex_map: np.ndarray) -> np.ndarray:
    v = len(vertex_map)
    edges = {}
    for i in range(v):
        a, b = vertex_map[i], vertex_map[(i + 1) % v]
        # the image edge joins a and b: it is edge min index of the consecutive pair
        edges[i] = a if (a + 1) % v == b else b
    return np.array([edges[i] for i in range(v)], dtype=np.int64)


def polygon_symmetries(polygon: ConvexPolygon, rel_tol: float = 1e-7) -> tuple[Symmetry, ...]:
    """All isometries mapping ``polygon`` onto itself, the identity first."""
    x = polygon.vertices
    c = polygon.centroid
    rel = x - c
    scale = float(np.max(np.linalg.norm(rel, axis=1)))
    tol = rel_tol * scale
    out = []
    for reflect in (False, True):
        base = rel * np.array([1.0, -1.0]) if reflect else rel
        flip = np.diag([1.0, -1.0]) if reflect else np.eye(2)
        for j in range(len(x)):
            # rotation taking base[0] to rel[j]
            a0 = np.arctan2(base[0, 1], base[0, 0])
            a1 = np.arctan2(rel[j, 1], rel[j, 0])
            t = a1 - a0
            rot = np.array([[np.cos(t), -np.sin(t)], [np.sin(t), np.cos(t)]])
            image = base @ rot.T
            d = np.linalg.norm(image[:, None, :] - rel[None, :, :], axis=2)
            vmap = np.argmin(d, axis=1)
            if np.all(d[np.arange(len(x)), vmap] < tol) and len(set(vmap.tolist())) == len(x):
                matrix = rot @ flip
                out.append(Symmetry(matrix, c.copy(), vmap.astype(np.int64), _edge_map(vmap)))
    out.sort(key=lambda s: (s.is_reflection, not np.allclose(s.matrix, np.eye(2))))
    return tuple(out)
