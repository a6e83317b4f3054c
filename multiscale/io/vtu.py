"""States of the ring as VTU files for ParaView (meshio).

One file per state, three kinds of cells: the disks as ``vertex`` cells at their
centres with a ``radius`` point array (ParaView: Glyph filter, sphere scaled by
``radius``), the walls as ``line`` cells between their nodes, and the contact
forces as ``line`` cells from disk centre to disk centre (or to the contact
point on the wall) with a ``force`` cell array (N). Point array ``kind``: 0 wall
node, 1 disk centre, 2 contact point; cell array ``kind``: 0 disk, 1 wall,
2 disk-disk contact, 3 disk-wall contact.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

__all__ = ["read_state_vtu", "write_state_vtu"]


def write_state_vtu(path, model, x, threshold_n: float = 0.0) -> Path:
    """Write state ``x`` of ``model`` (a :class:`multiscale.ring.model.RingModel`) to ``path``."""
    import meshio

    x = np.asarray(x, dtype=float)
    n, d = model.n_nodes, model.n_disks
    c = model.contacts(x, threshold_n=threshold_n)
    contact_points = c["pw_point"]
    points2 = np.vstack([x[:n], x[n:], contact_points])
    points = np.column_stack([points2, np.zeros(len(points2))])
    radius = np.concatenate([np.zeros(n), model.radii_mm, np.zeros(len(contact_points))])
    kind = np.concatenate([np.zeros(n), np.ones(d), np.full(len(contact_points), 2.0)])
    pp_lines = n + c["pp"]
    pw_lines = np.column_stack([n + c["pw"][:, 0], n + d + np.arange(len(contact_points))])
    lines = np.vstack([model.ring.bonds, pp_lines, pw_lines]).astype(np.int64)
    n_walls = len(model.ring.bonds)
    cells = [("vertex", (n + np.arange(d)).reshape(-1, 1)), ("line", lines)]
    force_lines = np.concatenate([np.zeros(n_walls), c["pp_force"], c["pw_force"]])
    kind_lines = np.concatenate([np.ones(n_walls), np.full(len(pp_lines), 2.0),
                                 np.full(len(pw_lines), 3.0)])
    mesh = meshio.Mesh(
        points, cells, point_data={"radius": radius, "kind": kind},
        cell_data={"force": [np.zeros(d), force_lines], "kind": [np.zeros(d), kind_lines]})
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    mesh.write(path)
    return path


def read_state_vtu(path) -> dict:
    """Read a file of :func:`write_state_vtu` back: disks, walls and contacts as arrays."""
    import meshio

    mesh = meshio.read(path)
    pts = mesh.points[:, :2]
    kinds = mesh.point_data["kind"]
    lines = mesh.cells_dict["line"]
    line_kind = mesh.cell_data_dict["kind"]["line"]
    line_force = mesh.cell_data_dict["force"]["line"]
    disks = kinds == 1
    return {"disk_centres": pts[disks], "disk_radii": mesh.point_data["radius"][disks],
            "nodes": pts[kinds == 0], "walls": lines[line_kind == 1],
            "contacts": lines[line_kind >= 2], "contact_forces": line_force[line_kind >= 2]}
