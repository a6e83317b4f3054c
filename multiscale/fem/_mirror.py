"""Mirror-symmetric meshes: a half meshed by gmsh, reflected about its cut (the axis).

A symmetric problem on a mesh that is not symmetric has a solution that is symmetric
only to the discretisation error; on the reflected mesh it is symmetric to the
solver's tolerance, which is what a symmetry test can check.
"""

from __future__ import annotations

import numpy as np
from skfem import MeshTri

from multiscale.errors import GeometryError

__all__ = ["check_symmetric", "mirror_matrix", "mirrored"]

#: Distance (mm) within which a node lies on the axis or two points are mirror images.
_TOL = 1e-6


def mirror_matrix(direction) -> np.ndarray:
    """The reflection (2, 2) about a line along ``direction``: 2 d d^T - I."""
    d = np.asarray(direction, float) / np.linalg.norm(direction)
    return 2.0 * np.outer(d, d) - np.eye(2)


def reflect(points, point, direction) -> np.ndarray:
    """``points`` (n, 2) reflected about the line through ``point`` along ``direction``."""
    p = np.asarray(point, float)
    return (np.asarray(points, float) - p) @ mirror_matrix(direction).T + p


def check_symmetric(vertices, centres, radii, point, direction) -> np.ndarray:
    """The mirror partner of each disk (its own index for a disk on the axis).

    Raises
    ------
    GeometryError
        if the cell's vertices or the disks are not symmetric about the axis.
    """
    image = reflect(vertices, point, direction)
    if np.max(np.min(np.linalg.norm(image[:, None] - vertices[None], axis=2), axis=1)) > _TOL:
        raise GeometryError("the cell is not symmetric about the mirror axis "
                            f"{np.round(point, 4).tolist()} + s {np.round(direction, 4).tolist()}; "
                            "give its symmetry axis or no mirror_axis")
    image = reflect(centres, point, direction)
    distance = np.linalg.norm(image[:, None] - centres[None], axis=2)
    partners = np.argmin(distance, axis=1)
    rows = np.arange(len(centres))
    bad = (distance[rows, partners] > _TOL) | (np.abs(radii[partners] - radii) > _TOL)
    if np.any(bad):
        raise GeometryError(f"disks {np.flatnonzero(bad).tolist()} have no mirror image about "
                            "the axis; a mirrored mesh needs a symmetric packing (or give no "
                            "mirror_axis)")
    return partners


def mirrored(half, point, direction, partners):
    """The whole mesh from ``half`` (a FemMesh on the left of the axis, with the cut
    curves in the boundary ``axis``), its reflection appended.

    Subdomain ``disk_<k>`` of the half becomes disk k's left part and, reflected, the
    right part of its partner ``partners[k]``; boundaries likewise; ``axis`` is dropped
    (it is inside the whole).
    """
    from multiscale.fem.meshing import FemMesh

    mesh = half.mesh
    p, t = mesh.p, mesh.t
    d = np.asarray(direction, float) / np.linalg.norm(direction)
    offset = p.T - np.asarray(point, float)
    on_axis = np.abs(offset[:, 0] * d[1] - offset[:, 1] * d[0]) < _TOL
    image = np.arange(p.shape[1])
    image[~on_axis] = p.shape[1] + np.arange(np.count_nonzero(~on_axis))
    points = np.hstack([p, reflect(p.T[~on_axis], point, direction).T])
    n_el = t.shape[1]
    whole = MeshTri(points, np.hstack([t, image[t][[0, 2, 1]]]), sort_t=False)
    name_of = {f"disk_{k}": f"disk_{int(j)}" for k, j in enumerate(partners)}
    subdomains = {}
    for name, elements in mesh.subdomains.items():
        if name.startswith("gmsh:"):
            continue
        subdomains.setdefault(name, []).append(elements)
        subdomains.setdefault(name_of.get(name, name), []).append(elements + n_el)
    facet_of = {tuple(sorted(f)): i for i, f in enumerate(whole.facets.T)}
    boundaries = {}
    for name, facets in mesh.boundaries.items():
        if name == "axis" or name.startswith("gmsh:"):
            continue
        edges = mesh.facets[:, facets].T
        mirror_name = name
        if name.endswith("_surface") and name[:-8] in name_of:
            mirror_name = name_of[name[:-8]] + "_surface"
        for key, pairs in ((name, edges), (mirror_name, image[edges])):
            boundaries.setdefault(key, []).append(
                [facet_of[tuple(sorted(e))] for e in pairs])
    whole = MeshTri(points, whole.t, sort_t=False,
                    _boundaries={k: np.unique(np.concatenate(v)).astype(np.int64)
                                 for k, v in boundaries.items()},
                    _subdomains={k: np.unique(np.concatenate(v)).astype(np.int64)
                                 for k, v in subdomains.items()})
    return FemMesh(mesh=whole, recipe=half.recipe, parameters=half.parameters, path=half.path)
