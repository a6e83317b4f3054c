"""gmsh/OpenCASCADE plumbing: a scratch model, the wall footprint face, solids, meshes.

Everything here works in the current gmsh model; :func:`occ_model` opens one
(initialising gmsh if needed) and removes it afterwards, restoring the options
it changed, so that other users of gmsh in the same process are not disturbed.
"""

from __future__ import annotations

import contextlib
import itertools
import logging
import os
import sys
from collections.abc import Iterator

import gmsh
import numpy as np

from multiscale.errors import GeometryError
from multiscale.export.hinges import HingeLayout

logger = logging.getLogger(__name__)

__all__ = []

_counter = itertools.count()

#: Mesh options for print meshes: curves split by curvature (96 segments per turn,
#: a chord sagitta of 5e-4 r), vertical curves in one segment, no interior refinement.
_MESH_OPTIONS = {
    "General.Terminal": 0,
    "Mesh.MeshSizeFromCurvature": 96,
    "Mesh.MeshSizeMin": 0.1,
    "Mesh.MeshSizeMax": 4.0,
    "Mesh.MeshSizeExtendFromBoundary": 0,
    "Mesh.Algorithm": 6,
}


@contextlib.contextmanager
def occ_model(name: str) -> Iterator[None]:
    """A fresh gmsh model named after ``name``; removed (and gmsh finalised if we
    started it) on exit, with the options of :data:`_MESH_OPTIONS` restored."""
    started = not gmsh.isInitialized()
    if started:
        gmsh.initialize(interruptible=False)
    saved = {key: gmsh.option.getNumber(key) for key in _MESH_OPTIONS}
    previous = gmsh.model.getCurrent() if not started else None
    for key, value in _MESH_OPTIONS.items():
        gmsh.option.setNumber(key, value)
    model = f"multiscale-export-{name}-{next(_counter)}"
    gmsh.model.add(model)
    try:
        yield
    finally:
        gmsh.model.setCurrent(model)
        gmsh.model.remove()
        for key, value in saved.items():
            gmsh.option.setNumber(key, value)
        if started:
            gmsh.finalize()
        elif previous:
            with contextlib.suppress(Exception):
                gmsh.model.setCurrent(previous)


def place(dim_tags, origin, angle: float) -> None:
    """Turn entities by ``angle`` (rad) about the z axis, then move the origin to ``origin``."""
    occ = gmsh.model.occ
    if angle:
        occ.rotate(dim_tags, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, angle)
    occ.translate(dim_tags, float(origin[0]), float(origin[1]), 0.0)


def footprint_face(layout: HingeLayout, bonds=None) -> list[tuple[int, int]]:
    """Build the wall footprint (see :mod:`multiscale.export.hinges`) as a plane face at z = 0.

    Every wall is its outline with a hinge at each end
    (:meth:`multiscale.geometry.Ring.wall_outline`, the outline the FEM meshes too),
    fused with a disk of radius t/2 at every node. ``bonds`` (indices) limits it to
    those walls and their nodes.
    """
    occ, ring = gmsh.model.occ, layout.ring
    w = layout.half_width
    bonds = np.arange(ring.n_bonds) if bonds is None else np.unique(np.asarray(bonds))
    nodes = np.unique(ring.bonds[bonds])
    walls = [(2, ring.wall_outline(int(b)).to_occ(occ)[0]) for b in bonds]
    walls += [(2, occ.addDisk(float(x), float(y), 0.0, w, w)) for x, y in ring.nodes[nodes]]
    face, _ = occ.fuse(walls[:1], walls[1:])
    if len(face) != 1:
        raise GeometryError(f"the wall footprint came out as {len(face)} pieces instead of one; "
                            "check wall_thickness and the radii")
    return face


def polygon_face(points: np.ndarray) -> int:
    """A plane face at z = 0 bounded by the polygon ``points`` (P, 2)."""
    occ = gmsh.model.occ
    tags = [occ.addPoint(float(x), float(y), 0.0) for x, y in points]
    lines = [occ.addLine(tags[k], tags[(k + 1) % len(tags)]) for k in range(len(tags))]
    return occ.addPlaneSurface([occ.addCurveLoop(lines)])


def extruded(faces, z0: float, height: float) -> list[tuple[int, int]]:
    """Volumes of ``faces`` (moved to z = z0) extruded by ``height``; the faces are consumed."""
    occ = gmsh.model.occ
    if z0:
        occ.translate(faces, 0.0, 0.0, z0)
    return [dt for dt in occ.extrude(faces, 0.0, 0.0, height) if dt[0] == 3]


def cylinder(x: float, y: float, z0: float, height: float, radius: float) -> tuple[int, int]:
    return 3, gmsh.model.occ.addCylinder(float(x), float(y), z0, 0.0, 0.0, height, radius)


def single_volume(dim_tags) -> int:
    """The tag of the one volume in ``dim_tags``; anything else in the model is removed."""
    occ = gmsh.model.occ
    volumes = [t for d, t in dim_tags if d == 3]
    if len(volumes) != 1:
        raise GeometryError(f"the part came out as {len(volumes)} solids instead of one")
    occ.synchronize()
    keep = {(3, volumes[0])}
    stray = [dt for dt in gmsh.model.getEntities(3) if dt not in keep]
    if stray:
        occ.remove(stray, recursive=True)
    occ.synchronize()
    boundary = {abs(t) for _, t in gmsh.model.getBoundary([(3, volumes[0])], oriented=False)}
    loose = [(2, t) for _, t in gmsh.model.getEntities(2) if t not in boundary]
    if loose:
        occ.remove(loose, recursive=True)
        occ.synchronize()
    return volumes[0]


def volume_of(tag: int) -> float:
    """Volume of an OCC solid, mm3."""
    return float(gmsh.model.occ.getMass(3, tag))


def surface_mesh(volume: int) -> tuple[np.ndarray, np.ndarray]:
    """Triangulate the boundary of ``volume``: vertices (V, 3) and faces (F, 3), outward.

    Vertical curves get one segment (the walls are prisms), curved curves 96
    segments per turn; each face's triangles are flipped to the volume's outward
    side from the sign gmsh gives the face in the volume's oriented boundary.
    """
    model = gmsh.model
    model.occ.synchronize()
    for _, curve in model.getEntities(1):
        x0, y0, z0, x1, y1, z1 = model.getBoundingBox(1, curve)
        if max(x1 - x0, y1 - y0) < 1e-5 and z1 - z0 > 1e-5:
            model.mesh.setTransfiniteCurve(curve, 2)
    model.mesh.generate(2)
    node_tags, coords, _ = model.mesh.getNodes()
    index = np.full(int(node_tags.max()) + 1, -1, dtype=np.int64)
    index[node_tags.astype(np.int64)] = np.arange(len(node_tags))
    vertices = coords.reshape(-1, 3)
    faces, surfaces = [], []
    for _, surface in model.getBoundary([(3, volume)], oriented=False):
        types, _, nodes = model.mesh.getElements(2, abs(surface))
        for kind, conn in zip(types, nodes, strict=True):
            if kind != 2:
                raise GeometryError(f"unexpected element type {kind} in a print mesh")
            faces.append(index[conn.astype(np.int64)].reshape(-1, 3))
            surfaces.append(np.full(len(faces[-1]), len(surfaces), dtype=np.int64))
    faces, surfaces = np.vstack(faces), np.concatenate(surfaces)
    used = np.unique(faces)
    remap = np.full(len(vertices), -1, dtype=np.int64)
    remap[used] = np.arange(len(used))
    vertices, faces = vertices[used], remap[faces]
    faces = _oriented(faces, surfaces)
    if _signed_volume(vertices, faces) < 0.0:
        faces = faces[:, ::-1]
    logger.debug("meshed volume %d: %d vertices, %d triangles", volume, len(vertices), len(faces))
    return np.ascontiguousarray(vertices), np.ascontiguousarray(faces)


def _oriented(faces: np.ndarray, surfaces: np.ndarray) -> np.ndarray:
    """Flip whole surfaces so that every edge is crossed in opposite directions.

    gmsh orients each surface's triangles consistently but not all surfaces alike;
    a breadth-first walk over the surfaces, through their shared edges, fixes that.
    """
    edges = faces[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2)
    owner = np.repeat(surfaces, 3)
    forward = edges[:, 0] < edges[:, 1]
    key = np.where(forward, edges[:, 0], edges[:, 1]) * (faces.max() + 1) + np.where(
        forward, edges[:, 1], edges[:, 0])
    order = np.argsort(key, kind="stable")
    key, owner, forward = key[order], owner[order], forward[order]
    pair = np.flatnonzero(key[1:] == key[:-1])
    n = int(surfaces.max()) + 1
    links: list[list[tuple[int, bool]]] = [[] for _ in range(n)]
    for a, b, flip in zip(owner[pair], owner[pair + 1], forward[pair] == forward[pair + 1],
                          strict=True):
        if a != b:
            links[a].append((int(b), bool(flip)))
            links[b].append((int(a), bool(flip)))
    flipped = np.full(n, -1, dtype=np.int64)
    for root in range(n):
        if flipped[root] >= 0:
            continue
        flipped[root] = 0
        stack = [root]
        while stack:
            a = stack.pop()
            for b, flip in links[a]:
                if flipped[b] < 0:
                    flipped[b] = flipped[a] ^ int(flip)
                    stack.append(b)
    out = faces.copy()
    turn = flipped[surfaces] == 1
    out[turn] = out[turn][:, ::-1]
    return out


def _signed_volume(vertices: np.ndarray, faces: np.ndarray) -> float:
    a, b, c = (vertices[faces[:, k]] for k in range(3))
    return float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)


@contextlib.contextmanager
def _quiet_stdout() -> Iterator[None]:
    """Send file descriptor 1 to /dev/null (OpenCASCADE's STEP writer prints there)."""
    sys.stdout.flush()
    saved = os.dup(1)
    try:
        with open(os.devnull, "wb") as null:
            os.dup2(null.fileno(), 1)
        yield
    finally:
        os.dup2(saved, 1)
        os.close(saved)


def write_step(path) -> None:
    """Write the current model's solids to a STEP file (OpenCASCADE's writer, mm)."""
    gmsh.model.occ.synchronize()
    with _quiet_stdout():
        gmsh.write(str(path))


def step_volume(path) -> float:
    """Total volume of the solids in a STEP file, re-imported through OpenCASCADE, mm3."""
    with occ_model("step"), _quiet_stdout():
        shapes = gmsh.model.occ.importShapes(str(path))
        gmsh.model.occ.synchronize()
        return sum(volume_of(t) for d, t in shapes if d == 3)
