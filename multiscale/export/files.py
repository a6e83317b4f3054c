"""Print files: binary STL (own writer and reader) and 3MF (written with trimesh).

STL has no unit; slicers read it as mm, which is what these files hold. 3MF
carries ``unit="millimeter"``; each part is one ``<object>`` and each copy of it
one ``<item>`` of the build with its placement.
"""

from __future__ import annotations

import logging
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from multiscale.errors import ConfigError

logger = logging.getLogger(__name__)

__all__ = ["MeshPart", "read_stl", "write_3mf", "write_stl"]

_STL_RECORD = np.dtype([("normal", "<f4", 3), ("vertices", "<f4", (3, 3)), ("attr", "<u2")])


@dataclass(frozen=True, eq=False)
class MeshPart:
    """A named triangle mesh and the placements of its copies in a 3MF build.

    Attributes
    ----------
    name : str
    vertices : (V, 3) float array, mm
    faces : (F, 3) int array, counter-clockwise seen from outside
    placements : sequence of (4, 4) arrays
        Rigid transforms of the copies (mm); one identity transform by default.
    """

    name: str
    vertices: np.ndarray
    faces: np.ndarray
    placements: Sequence[np.ndarray] = (np.eye(4),)


def write_stl(path: str | Path, vertices: np.ndarray, faces: np.ndarray,
              name: str = "part") -> Path:
    """Write a binary STL (little-endian float32, facet normals from the winding)."""
    path = Path(path)
    tri = np.asarray(vertices, dtype=float)[np.asarray(faces)]
    normals = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    lengths = np.linalg.norm(normals, axis=1, keepdims=True)
    normals = np.divide(normals, lengths, out=np.zeros_like(normals), where=lengths > 0)
    records = np.zeros(len(tri), dtype=_STL_RECORD)
    records["normal"], records["vertices"] = normals, tri
    header = f"multiscale {name} (mm)".encode("ascii", "replace")[:80].ljust(80, b" ")
    with path.open("wb") as handle:
        handle.write(header)
        handle.write(np.uint32(len(tri)).tobytes())
        handle.write(records.tobytes())
    logger.debug("wrote %s: %d triangles", path, len(tri))
    return path


def read_stl(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """Read a binary STL; vertices with equal coordinates become one vertex.

    Returns
    -------
    vertices : (V, 3) float array
    faces : (F, 3) int array
    """
    data = Path(path).read_bytes()
    if len(data) < 84:
        raise ConfigError(f"{str(path)!r} is too short to be a binary STL")
    count = int(np.frombuffer(data, dtype="<u4", count=1, offset=80)[0])
    if len(data) != 84 + count * _STL_RECORD.itemsize:
        raise ConfigError(f"{str(path)!r} is not a binary STL of {count} triangles")
    records = np.frombuffer(data, dtype=_STL_RECORD, count=count, offset=84)
    corners = records["vertices"].reshape(-1, 3).astype(float)
    vertices, inverse = np.unique(corners, axis=0, return_inverse=True)
    return vertices, inverse.reshape(-1, 3)


def write_3mf(path: str | Path, parts: Sequence[MeshPart]) -> Path:
    """Write a 3MF file with one object per part and one build item per placement."""
    import trimesh

    scene = trimesh.Scene()
    for part in parts:
        mesh = trimesh.Trimesh(part.vertices, part.faces, process=False)
        for k, placement in enumerate(part.placements):
            node = part.name if len(part.placements) == 1 else f"{part.name}#{k + 1}"
            if k == 0:
                scene.add_geometry(mesh, geom_name=part.name, node_name=node,
                                   transform=np.asarray(placement, dtype=float))
            else:
                scene.graph.update(frame_to=node, frame_from=scene.graph.base_frame,
                                   matrix=np.asarray(placement, dtype=float),
                                   geometry=part.name)
    path = Path(path)
    path.write_bytes(trimesh.exchange.threemf.export_3MF(scene))
    logger.debug("wrote %s: %d objects", path, len(parts))
    return path
