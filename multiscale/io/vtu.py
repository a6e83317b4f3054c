"""States of the ring as VTU files, and ramps as PVD time series, for ParaView.

One VTU file per state (:func:`write_state_vtu`), an unstructured grid with

- points: the wall nodes, the disk centres, and the contact points on the wall faces;
- cells: the disks as ``vertex`` cells at their centres, the walls as ``line`` cells
  between their nodes, the contacts as ``line`` cells from disk centre to disk centre
  or to the contact point on the wall;
- point data ``radius`` (mm; ParaView: Glyph filter, sphere scaled by ``radius``),
  ``displacement`` (mm, three components, z = 0: the move of each wall node and disk
  centre since a reference state, the start of the ramp; 0 at contact points) and
  ``kind``;
- cell data ``force`` (N): on a wall the axial force of its bond, ``k_b (L_b - L^0_b)``,
  tension positive; on a contact its normal force (repulsive, > 0); 0 on a disk; and
  ``kind``;
- field data: the ``kind`` codes by name (below), and for the states of a ramp the step
  and its load (``step``, ``pressure_mpa``, ``cord_tension_n``, ``shear_force_n``,
  ``pressure_equivalent_mpa``, ``shear_displacement_mm``, ``TimeValue`` = the step).

``kind`` is an integer code named in the field data of every file: one array per name,
holding its code, ``point_kind_<name>`` for :data:`POINT_KINDS` (``wall_node`` 0,
``disk_centre`` 1, ``contact_point`` 2) and ``cell_kind_<name>`` for :data:`CELL_KINDS`
(``disk`` 0, ``wall`` 1, ``disk_disk_contact`` 2, ``disk_wall_contact`` 3). ParaView:
Threshold on ``kind`` picks one category, e.g. the walls with 1 to 1.

A whole ramp (:func:`write_ramp_pvd`) is one VTU per load step in a folder beside a
``.pvd`` collection whose time step is the step index (ParaView: open the ``.pvd`` and
play; the load of each step is in its field data). The files are ASCII XML with floats
written to round-trip exactly, and are written atomically (mode 0644).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from multiscale.errors import ConfigError, ParameterError
from multiscale.io._atomic import write_atomic

__all__ = ["CELL_KINDS", "POINT_KINDS", "read_ramp_pvd", "read_state_vtu", "write_ramp_pvd",
           "write_state_vtu"]

#: Codes of the point array ``kind``.
POINT_KINDS = {"wall_node": 0, "disk_centre": 1, "contact_point": 2}
#: Codes of the cell array ``kind``.
CELL_KINDS = {"disk": 0, "wall": 1, "disk_disk_contact": 2, "disk_wall_contact": 3}

_VTK_VERTEX, _VTK_LINE = 1, 3
_VTK_TYPES = {np.dtype(np.float64): "Float64", np.dtype(np.int64): "Int64",
              np.dtype(np.int32): "Int32", np.dtype(np.uint8): "UInt8"}


# ------------------------------------------------------------------ one state
def _state_arrays(model, x, reference, threshold_n: float) -> dict:
    """Points, cells and data of state ``x`` of ``model``."""
    x = np.asarray(x, dtype=float).reshape(-1, 2)
    reference = np.asarray(reference, dtype=float).reshape(-1, 2)
    if x.shape != (model.n_rows, 2) or reference.shape != x.shape:
        raise ParameterError(
            f"a state of this model has shape {(model.n_rows, 2)}, got "
            f"{x.shape} (state) and {reference.shape} (reference); write states of the model "
            "they came from")
    n, d = model.n_nodes, model.n_disks
    turn = model.disk_turns(x) - model.disk_turns(reference)
    x, reference = x[: n + d], reference[: n + d]
    c = model.contacts(x, threshold_n=threshold_n)
    m = len(c["pw_point"])
    points = np.vstack([x, c["pw_point"].reshape(-1, 2)])
    move = np.vstack([x - reference, np.zeros((m, 2))])
    bonds = np.asarray(model.bonds, dtype=np.int64)
    pp = n + np.asarray(c["pp"], dtype=np.int64).reshape(-1, 2)
    pw = np.column_stack([n + np.asarray(c["pw"], dtype=np.int64).reshape(-1, 2)[:, 0],
                          n + d + np.arange(m, dtype=np.int64)])
    lines = np.vstack([bonds, pp, pw]).astype(np.int64)
    kinds = CELL_KINDS
    return {
        "points": np.column_stack([points, np.zeros(len(points))]),
        "vertices": n + np.arange(d, dtype=np.int64),
        "lines": lines,
        "point_data": {
            "radius": np.concatenate([np.zeros(n), model.radii_mm, np.zeros(m)]),
            "rotation_rad": np.concatenate([np.zeros(n), turn, np.zeros(m)]),
            "displacement": np.column_stack([move, np.zeros(len(move))]),
            "kind": np.concatenate([
                np.full(n, POINT_KINDS["wall_node"]), np.full(d, POINT_KINDS["disk_centre"]),
                np.full(m, POINT_KINDS["contact_point"])]).astype(np.int32),
        },
        "cell_data": {
            "force": np.concatenate([np.zeros(d), model.bond_forces(x), c["pp_force"],
                                     c["pw_force"]]),
            "kind": np.concatenate([
                np.full(d, kinds["disk"]), np.full(len(bonds), kinds["wall"]),
                np.full(len(pp), kinds["disk_disk_contact"]),
                np.full(len(pw), kinds["disk_wall_contact"])]).astype(np.int32),
        },
    }


def _data_array(parent, name: str | None, values, components: int | None = None,
                tag: str = "DataArray"):
    values = np.asarray(values)
    attrib = {"type": _VTK_TYPES[values.dtype]}
    if name is not None:
        attrib["Name"] = name
    if components is not None:
        attrib["NumberOfComponents"] = str(components)
    attrib["format"] = "ascii"
    if tag == "DataArray" and parent.tag == "FieldData":
        attrib["NumberOfTuples"] = str(len(values.reshape(-1)))
    element = ET.SubElement(parent, tag, attrib)
    flat = values.reshape(-1)
    if values.dtype.kind == "f":
        element.text = " ".join(repr(float(v)) for v in flat)
    else:
        element.text = " ".join(str(int(v)) for v in flat)
    return element


def _vtu_tree(arrays: dict, field_data: dict) -> ET.ElementTree:
    root = ET.Element("VTKFile", type="UnstructuredGrid", version="1.0",
                      byte_order="LittleEndian", header_type="UInt64")
    grid = ET.SubElement(root, "UnstructuredGrid")
    fd = ET.SubElement(grid, "FieldData")
    for name, value in field_data.items():
        _data_array(fd, name, np.atleast_1d(np.asarray(value)))
    vertices, lines = arrays["vertices"], arrays["lines"]
    n_cells = len(vertices) + len(lines)
    piece = ET.SubElement(grid, "Piece", NumberOfPoints=str(len(arrays["points"])),
                          NumberOfCells=str(n_cells))
    pts = ET.SubElement(piece, "Points")
    _data_array(pts, "Points", arrays["points"], 3)
    cells = ET.SubElement(piece, "Cells")
    connectivity = np.concatenate([vertices, lines.reshape(-1)]).astype(np.int64)
    offsets = np.concatenate([np.arange(1, len(vertices) + 1),
                              len(vertices) + 2 * np.arange(1, len(lines) + 1)]).astype(np.int64)
    types = np.concatenate([np.full(len(vertices), _VTK_VERTEX),
                            np.full(len(lines), _VTK_LINE)]).astype(np.uint8)
    _data_array(cells, "connectivity", connectivity)
    _data_array(cells, "offsets", offsets)
    _data_array(cells, "types", types)
    point_data = ET.SubElement(piece, "PointData", Scalars="radius", Vectors="displacement")
    for name, values in arrays["point_data"].items():
        _data_array(point_data, name, values, values.shape[1] if values.ndim == 2 else None)
    cell_data = ET.SubElement(piece, "CellData", Scalars="force")
    for name, values in arrays["cell_data"].items():
        _data_array(cell_data, name, values)
    ET.indent(root)
    return ET.ElementTree(root)


def _kind_field_data() -> dict:
    names = {f"point_kind_{k}": np.int32(v) for k, v in POINT_KINDS.items()}
    names.update({f"cell_kind_{k}": np.int32(v) for k, v in CELL_KINDS.items()})
    return names


def _write_xml(path: Path, tree: ET.ElementTree) -> Path:
    def write(fh):
        fh.write('<?xml version="1.0"?>\n')
        tree.write(fh, encoding="unicode")
        fh.write("\n")

    return write_atomic(path, write)


def write_state_vtu(path, model, x, threshold_n: float = 0.0, reference=None,
                    field_data: dict | None = None) -> Path:
    """Write state ``x`` of ``model`` (a :class:`multiscale.ring.model.RingModel`) to ``path``.

    Parameters
    ----------
    path : str or Path
    model : RingModel
    x : (model.n_rows, 2) array
        The state, mm (with friction its last rows are the disks' arc coordinates: the
        disks' turn is written as ``rotation_rad``).
    threshold_n : float
        Contacts with a smaller force are left out.
    reference : (model.n_rows, 2) array, optional
        The state the ``displacement`` is counted from (default: the model's initial
        state).
    field_data : dict, optional
        Extra numbers to store by name (e.g. the step and its load).
    """
    reference = model.initial_state() if reference is None else reference
    arrays = _state_arrays(model, x, reference, threshold_n)
    fields = _kind_field_data()
    for name, value in (field_data or {}).items():
        value = np.asarray(value)
        fields[name] = value.astype(np.int64 if value.dtype.kind in "iub" else np.float64)
    return _write_xml(Path(path), _vtu_tree(arrays, fields))


def read_state_vtu(path) -> dict:
    """Read a file of :func:`write_state_vtu` back (meshio): disks, walls, contacts as arrays.

    Returns a dict: ``disk_centres`` (D, 2), ``disk_radii`` (D,), ``nodes`` (N, 2),
    ``displacement`` (N + D, 2) of the nodes then disks, ``walls`` (B, 2) node pairs,
    ``wall_forces`` (B,), ``contacts`` (C, 2) point pairs, ``contact_forces`` (C,) and
    ``field_data`` (name -> array).
    """
    import meshio

    mesh = meshio.read(path)
    fields = {k: np.asarray(v) for k, v in mesh.field_data.items()}
    # the codes by name in the file; files of before the names were stored used the same
    point_code = {k: int(fields.get(f"point_kind_{k}", [v])[0]) for k, v in POINT_KINDS.items()}
    cell_code = {k: int(fields.get(f"cell_kind_{k}", [v])[0]) for k, v in CELL_KINDS.items()}
    pts = mesh.points[:, :2]
    kinds = mesh.point_data["kind"]
    lines = mesh.cells_dict["line"]
    line_kind = mesh.cell_data_dict["kind"]["line"]
    line_force = mesh.cell_data_dict["force"]["line"]
    disks = kinds == point_code["disk_centre"]
    nodes = kinds == point_code["wall_node"]
    walls = line_kind == cell_code["wall"]
    contacts = np.isin(line_kind, [cell_code["disk_disk_contact"],
                                   cell_code["disk_wall_contact"]])
    return {"disk_centres": pts[disks], "disk_radii": mesh.point_data["radius"][disks],
            "nodes": pts[nodes],
            "displacement": mesh.point_data.get("displacement", np.zeros((len(pts), 3)))[
                nodes | disks, :2],
            "walls": lines[walls], "wall_forces": line_force[walls],
            "contacts": lines[contacts], "contact_forces": line_force[contacts],
            "field_data": fields}


# ------------------------------------------------------------ a ramp as a PVD
def write_ramp_pvd(path, model, ramp, threshold_n: float = 1e-4) -> Path:
    """Write every step of ``ramp`` as a VTU file and a PVD collection of them at ``path``.

    The VTU files go into a folder named after the PVD file (``bulk.pvd`` ->
    ``bulk/bulk_0000.vtu``, ...; files of an earlier, longer ramp there are removed);
    time step k of the collection is step k of the ramp, its ``displacement`` counted
    from step 0.

    Parameters
    ----------
    path : str or Path
        The ``.pvd`` file.
    model : RingModel
        The model the ramp was run on.
    ramp : multiscale.ring.ramp.Ramp
    threshold_n : float
        Contacts with a smaller force are left out (default: the ramps' network
        threshold, :data:`multiscale.ring.ramp.CONTACT_THRESHOLD_N`).

    Returns
    -------
    Path
        The PVD file.
    """
    path = Path(path)
    if path.suffix != ".pvd":
        raise ParameterError(f"a PVD file's name ends in .pvd, got {str(path)!r} (its VTU "
                             "files go into the folder of the same name without .pvd)")
    states = np.asarray(ramp.states, dtype=float)
    if len(states) != len(ramp.steps) or not len(states):
        raise ParameterError(f"the ramp has {len(ramp.steps)} step records and {len(states)} "
                             "states; give a ramp of quasi_static with at least one step")
    folder = path.with_suffix("")
    width = max(4, len(str(len(states) - 1)))
    root = ET.Element("VTKFile", type="Collection", version="0.1", byte_order="LittleEndian")
    collection = ET.SubElement(root, "Collection")
    names = set()
    for record, x in zip(ramp.steps, states, strict=True):
        name = f"{folder.name}_{record.step:0{width}d}.vtu"
        names.add(name)
        write_state_vtu(folder / name, model, x, threshold_n=threshold_n, reference=states[0],
                        field_data={
                            "step": record.step, "TimeValue": float(record.step),
                            "pressure_mpa": record.pressure_mpa,
                            "cord_tension_n": record.cord_tension_n,
                            "shear_force_n": record.shear_force_n,
                            "pressure_equivalent_mpa": record.pressure_equivalent_mpa,
                            "shear_displacement_mm": record.shear_displacement_mm})
        ET.SubElement(collection, "DataSet", timestep=str(record.step), group="", part="0",
                      file=f"{folder.name}/{name}")
    ET.indent(root)
    written = _write_xml(path, ET.ElementTree(root))
    for stale in folder.glob(f"{folder.name}_*.vtu"):  # steps of an earlier, longer ramp
        if stale.name not in names and stale.stem[len(folder.name) + 1:].isdigit():
            stale.unlink()
    return written


def read_ramp_pvd(path) -> list[tuple[float, Path]]:
    """The ``(timestep, VTU file)`` pairs of a PVD collection, in the file's order."""
    path = Path(path)
    try:
        root = ET.parse(path).getroot()
    except (OSError, ET.ParseError) as exc:
        raise ConfigError(f"PVD file {str(path)!r} cannot be read: {exc}; write one with "
                          "write_ramp_pvd") from None
    return [(float(d.get("timestep")), path.parent / d.get("file"))
            for d in root.iter("DataSet")]
