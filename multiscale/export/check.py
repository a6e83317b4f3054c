"""Is a triangle mesh a printable solid? Closed, manifold, outward, of the right volume.

:func:`check_mesh` measures a mesh (pure numpy) and returns a :class:`MeshCheck`;
:func:`assert_printable` is the test helper that raises :class:`AssertionError`
with every failed condition in its message.

Definitions, for a mesh of vertices (V, 3) and triangles (F, 3):

- *closed*: every edge is shared by exactly two triangles;
- *manifold*: no edge has more than two triangles, and the triangles form one
  connected shell;
- *oriented*: the two triangles at each edge run it in opposite directions;
- *outward*: oriented and with positive signed volume
  ``V = 1/6 sum_f a_f . (b_f x c_f)`` (divergence theorem), which then is the
  volume of the solid.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

__all__ = ["MeshCheck", "assert_printable", "check_mesh", "signed_volume"]


def signed_volume(vertices: np.ndarray, faces: np.ndarray) -> float:
    """Signed volume enclosed by the triangles, mm3; > 0 when the normals point outward."""
    a, b, c = (np.asarray(vertices, dtype=float)[faces[:, k]] for k in range(3))
    return float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)


@dataclass(frozen=True)
class MeshCheck:
    """What :func:`check_mesh` found."""

    n_vertices: int
    n_triangles: int
    boundary_edges: int
    nonmanifold_edges: int
    misoriented_edges: int
    shells: int
    volume_mm3: float
    expected_volume_mm3: float | None
    bbox_min: tuple[float, float, float]
    bbox_max: tuple[float, float, float]

    @property
    def closed(self) -> bool:
        return self.boundary_edges == 0 and self.nonmanifold_edges == 0

    @property
    def manifold(self) -> bool:
        return self.nonmanifold_edges == 0 and self.shells == 1

    @property
    def outward(self) -> bool:
        return self.misoriented_edges == 0 and self.volume_mm3 > 0.0

    @property
    def volume_error(self) -> float | None:
        """Relative error of the volume against the expected one (None if not given)."""
        if self.expected_volume_mm3 is None:
            return None
        return self.volume_mm3 / self.expected_volume_mm3 - 1.0

    def problems(self, rtol: float = 0.01) -> list[str]:
        """The failed conditions, as sentences (empty if the mesh is printable)."""
        out = []
        if self.boundary_edges:
            out.append(f"{self.boundary_edges} open edges (the mesh has holes)")
        if self.nonmanifold_edges:
            out.append(f"{self.nonmanifold_edges} edges shared by more than two triangles")
        if self.shells != 1:
            out.append(f"{self.shells} separate shells instead of one")
        if self.misoriented_edges:
            out.append(f"{self.misoriented_edges} edges whose triangles disagree on orientation")
        if self.volume_mm3 <= 0.0:
            out.append(f"signed volume {self.volume_mm3:.6g} mm3 <= 0 (normals point inward)")
        error = self.volume_error
        if error is not None and abs(error) > rtol:
            out.append(f"volume {self.volume_mm3:.6g} mm3 differs from the expected "
                       f"{self.expected_volume_mm3:.6g} mm3 by {100 * error:.3g}% "
                       f"(tolerance {100 * rtol:g}%)")
        return out


def check_mesh(vertices, faces, expected_volume: float | None = None) -> MeshCheck:
    """Measure closedness, manifoldness, orientation and volume of a triangle mesh.

    Parameters
    ----------
    vertices : (V, 3) array of float, mm
    faces : (F, 3) array of int
        Vertex indices; vertices with equal coordinates should already be one vertex
        (:func:`multiscale.export.files.read_stl` merges them).
    expected_volume : float, optional
        The volume the solid should have, mm3 (e.g. footprint area times height).
    """
    vertices = np.asarray(vertices, dtype=float)
    faces = np.asarray(faces, dtype=np.int64).reshape(-1, 3)
    edges = faces[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2)
    forward = edges[:, 0] < edges[:, 1]
    lo, hi = np.minimum(edges[:, 0], edges[:, 1]), np.maximum(edges[:, 0], edges[:, 1])
    key = lo * (len(vertices) + 1) + hi
    unique, inverse, counts = np.unique(key, return_inverse=True, return_counts=True)
    # per undirected edge: how many uses run it low -> high
    runs_up = np.bincount(inverse, weights=forward, minlength=len(unique))
    two = counts == 2
    misoriented = int(np.count_nonzero(two & (runs_up != 1)))
    # shells: triangles joined through shared edges
    tri = np.repeat(np.arange(len(faces)), 3)
    order = np.argsort(inverse, kind="stable")
    same = np.flatnonzero(inverse[order][1:] == inverse[order][:-1])
    a, b = tri[order][same], tri[order][same + 1]
    graph = coo_matrix((np.ones(len(a)), (a, b)), shape=(len(faces), len(faces)))
    shells = connected_components(graph, directed=False)[0] if len(faces) else 0
    used = vertices[np.unique(faces)] if len(faces) else np.zeros((1, 3))
    return MeshCheck(
        n_vertices=int(len(np.unique(faces))), n_triangles=int(len(faces)),
        boundary_edges=int(np.count_nonzero(counts == 1)),
        nonmanifold_edges=int(np.count_nonzero(counts > 2)),
        misoriented_edges=misoriented, shells=int(shells),
        volume_mm3=signed_volume(vertices, faces) if len(faces) else 0.0,
        expected_volume_mm3=None if expected_volume is None else float(expected_volume),
        bbox_min=tuple(float(v) for v in used.min(axis=0)),
        bbox_max=tuple(float(v) for v in used.max(axis=0)),
    )


def assert_printable(vertices, faces, expected_volume: float | None = None,
                     rtol: float = 0.01, name: str = "mesh") -> MeshCheck:
    """Test helper: raise :class:`AssertionError` unless the mesh is a printable solid
    (closed, manifold, outward, volume within ``rtol``); return the check otherwise."""
    check = check_mesh(vertices, faces, expected_volume)
    problems = check.problems(rtol)
    if problems:
        raise AssertionError(f"{name} is not a printable solid: " + "; ".join(problems))
    return check
