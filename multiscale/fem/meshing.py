"""Meshes of the parts, made with gmsh's OpenCASCADE kernel (DESIGN.md section 5).

Each recipe builds one geometry from points, lines and circle arcs, names every
boundary that a condition or a contact uses as a physical group, refines the
mesh at the contact points with a Distance + Threshold size field, writes the
mesh (``.msh`` 4.1) and reads it back through meshio into a
:class:`skfem.MeshTri` whose ``boundaries`` and ``subdomains`` carry the names.

Cache
-----
A mesh is keyed by its recipe and parameters (a hash of both, with
:data:`RECIPE_VERSION`): ``<mesh_dir>/reference/<name>.msh`` (small meshes
committed for the tests) is looked up first, then ``<mesh_dir>/cache/<name>.msh``;
gmsh runs only when neither exists. ``mesh_dir`` defaults to the environment
variable ``MULTISCALE_MESH_DIR`` or ``./meshes``.

Lengths in mm. The contact refinement: element size ``contact_size`` within
``grading * contact_size`` of a contact point, then growing as the distance d,
``d / grading``, up to ``size``. A contact of half-width a thus has about
``grading`` elements across its half-width, whatever the load, for a few
thousand elements in all.
"""

from __future__ import annotations

import contextlib
import hashlib
import io
import json
import logging
import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from multiscale._validate import positive_length
from multiscale.errors import GeometryError, ParameterError

__all__ = [
    "RECIPE_VERSION",
    "FemMesh",
    "default_mesh_dir",
    "disk",
    "disk_quarter",
    "disk_pair_half",
    "disk_on_wall_half",
    "wall_segment",
    "hinge",
    "rigid_plate",
    "cell_with_disks",
]

log = logging.getLogger(__name__)

#: Bump when a recipe changes, so cached meshes are rebuilt.
RECIPE_VERSION = 1


@dataclass(frozen=True, eq=False)
class FemMesh:
    """A triangle mesh with named boundaries and subdomains.

    Attributes
    ----------
    mesh : skfem.MeshTri
        ``mesh.boundaries[name]`` are facet indices, ``mesh.subdomains[name]``
        element indices.
    recipe : str
    parameters : dict
    path : Path or None
        The ``.msh`` file it was read from.
    """

    mesh: object
    recipe: str
    parameters: dict = field(default_factory=dict)
    path: Path | None = None

    @property
    def points(self) -> np.ndarray:
        """Node coordinates, shape (n_nodes, 2), mm."""
        return self.mesh.p.T

    def edges(self, name: str) -> np.ndarray:
        """Node pairs of the boundary ``name``, shape (n_edges, 2)."""
        if name not in self.mesh.boundaries:
            raise ParameterError(f"mesh {self.recipe!r} has no boundary {name!r}; it has "
                                 f"{', '.join(sorted(self.mesh.boundaries))}")
        return self.mesh.facets[:, self.mesh.boundaries[name]].T

    def nodes(self, name: str) -> np.ndarray:
        """Sorted node indices of the boundary ``name``."""
        return np.unique(self.edges(name))

    def elements(self, name: str) -> np.ndarray:
        """Element indices of the subdomain ``name``."""
        if name not in self.mesh.subdomains:
            raise ParameterError(f"mesh {self.recipe!r} has no subdomain {name!r}; it has "
                                 f"{', '.join(sorted(self.mesh.subdomains))}")
        return self.mesh.subdomains[name]

    @property
    def min_edge_mm(self) -> float:
        """Shortest element edge, mm."""
        p = self.mesh.p
        e = self.mesh.facets
        return float(np.min(np.linalg.norm(p[:, e[0]] - p[:, e[1]], axis=0)))


def default_mesh_dir() -> Path:
    """``$MULTISCALE_MESH_DIR`` or ``./meshes``."""
    return Path(os.environ.get("MULTISCALE_MESH_DIR", "meshes"))


def _key(recipe: str, parameters: dict) -> str:
    text = json.dumps({"recipe": recipe, "version": RECIPE_VERSION, "parameters": parameters},
                      sort_keys=True)
    return f"{recipe}-{hashlib.sha1(text.encode()).hexdigest()[:12]}"


def _read(path: Path, recipe: str, parameters: dict) -> FemMesh:
    import meshio
    from skfem.io.meshio import from_meshio

    chatter = io.StringIO()
    with contextlib.redirect_stdout(chatter):  # meshio's gmsh reader prints
        data = meshio.read(path)
    if chatter.getvalue().strip():
        log.debug("meshio: %s", chatter.getvalue().strip())
    mesh = from_meshio(data)
    return FemMesh(mesh=mesh, recipe=recipe, parameters=parameters, path=path)


@contextlib.contextmanager
def _gmsh(name: str):
    import gmsh

    gmsh.initialize(readConfigFiles=False, interruptible=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.option.setNumber("General.NumThreads", 1)
        gmsh.option.setNumber("Mesh.MshFileVersion", 4.1)
        gmsh.option.setNumber("Mesh.Binary", 1)
        gmsh.option.setNumber("Mesh.Algorithm", 6)
        gmsh.option.setNumber("Mesh.MeshSizeExtendFromBoundary", 0)
        gmsh.option.setNumber("Mesh.MeshSizeFromPoints", 0)
        gmsh.option.setNumber("Mesh.MeshSizeFromCurvature", 0)
        gmsh.model.add(name)
        yield gmsh
    finally:
        gmsh.finalize()


def _build(recipe: str, parameters: dict, draw, mesh_dir) -> FemMesh:
    """Read the mesh of ``recipe`` from the cache, or run ``draw(gmsh, **parameters)``."""
    name = _key(recipe, parameters) + ".msh"
    root = default_mesh_dir() if mesh_dir is None else Path(mesh_dir)
    for folder in ("reference", "cache"):
        path = root / folder / name
        if path.exists():
            log.debug("mesh %s from %s", recipe, path)
            return _read(path, recipe, parameters)
    path = root / "cache" / name
    path.parent.mkdir(parents=True, exist_ok=True)
    log.info("meshing %s with gmsh -> %s", recipe, path)
    with _gmsh(recipe) as gmsh:
        draw(gmsh, **parameters)
        gmsh.model.mesh.generate(2)
        tmp = path.with_suffix(f".{os.getpid()}.msh")
        gmsh.write(str(tmp))
    os.replace(tmp, path)
    path.with_suffix(".json").write_text(json.dumps(
        {"recipe": recipe, "version": RECIPE_VERSION, "parameters": parameters}, indent=1))
    return _read(path, recipe, parameters)


# ----------------------------------------------------------------- helpers
def _refine(gmsh, points_xy, contact_size, grading, size):
    """Distance + Threshold fields: ``contact_size`` near the points, ``d / grading`` at a
    distance d, ``size`` far away."""
    f = gmsh.model.mesh.field
    if points_xy:
        # distance to the nearest contact point, as a formula (the points need not be
        # entities of the geometry)
        distance = f.add("MathEval")
        terms = [f"Sqrt((x-({x!r}))^2+(y-({y!r}))^2)" for x, y in points_xy]
        formula = terms[0]
        for term in terms[1:]:
            formula = f"Min({formula},{term})"
        f.setString(distance, "F", formula)
        threshold = f.add("Threshold")
        f.setNumber(threshold, "InField", distance)
        f.setNumber(threshold, "SizeMin", contact_size)
        f.setNumber(threshold, "SizeMax", size)
        f.setNumber(threshold, "DistMin", grading * contact_size)
        f.setNumber(threshold, "DistMax", grading * size)
        f.setAsBackgroundMesh(threshold)
    else:
        gmsh.option.setNumber("Mesh.MeshSizeMax", size)
        gmsh.option.setNumber("Mesh.MeshSizeMin", size)


def _polygon(gmsh, xy, names):
    """A polygon surface; ``names[i]`` names the edge from vertex i to i+1 (None: unnamed)."""
    occ = gmsh.model.occ
    pts = [occ.addPoint(x, y, 0.0) for x, y in xy]
    lines = [occ.addLine(pts[i], pts[(i + 1) % len(pts)]) for i in range(len(pts))]
    surface = occ.addPlaneSurface([occ.addCurveLoop(lines)])
    curves = {}
    for name, line in zip(names, lines, strict=True):
        if name:
            curves.setdefault(name, []).append(line)
    return surface, curves


def _half_disk(gmsh, centre, radius):
    """The right half (x >= centre) of a disk: curves 'lower', 'upper' and 'axis'."""
    occ = gmsh.model.occ
    cx, cy = centre
    c = occ.addPoint(cx, cy, 0.0)
    bottom = occ.addPoint(cx, cy - radius, 0.0)
    right = occ.addPoint(cx + radius, cy, 0.0)
    top = occ.addPoint(cx, cy + radius, 0.0)
    lower = occ.addCircleArc(bottom, c, right)
    upper = occ.addCircleArc(right, c, top)
    axis_top = occ.addLine(top, c)
    axis_bottom = occ.addLine(c, bottom)
    surface = occ.addPlaneSurface([occ.addCurveLoop([lower, upper, axis_top, axis_bottom])])
    return surface, {"lower": [lower], "upper": [upper], "axis": [axis_top, axis_bottom]}


def _name_groups(gmsh, surfaces: dict, curves: dict):
    gmsh.model.occ.synchronize()
    for name, tags in surfaces.items():
        gmsh.model.addPhysicalGroup(2, list(tags), name=name)
    for name, tags in curves.items():
        gmsh.model.addPhysicalGroup(1, list(tags), name=name)


def _check(**lengths):
    return {k: positive_length(k, v, GeometryError) for k, v in lengths.items()}


# ----------------------------------------------------------------- recipes
def _draw_disk(gmsh, diameter, contact_angles_deg, contact_size, grading, size):
    occ = gmsh.model.occ
    r = diameter / 2.0
    s = occ.addDisk(0.0, 0.0, 0.0, r, r)
    occ.synchronize()
    curves = [tag for _, tag in gmsh.model.getBoundary([(2, s)], oriented=False)]
    _name_groups(gmsh, {"disk": [s]}, {"surface": curves})
    pts = [(r * math.cos(math.radians(t)), r * math.sin(math.radians(t)))
           for t in contact_angles_deg]
    _refine(gmsh, pts, contact_size, grading, size)


def disk(diameter_mm, contact_angles_deg=(90.0, 270.0), contact_size_mm=0.01,
         grading=8.0, size_mm=1.0, mesh_dir=None) -> FemMesh:
    """A whole disk centred at the origin, refined at the contact angles.

    Groups: surface ``disk``; curve ``surface``.
    """
    params = _check(diameter=diameter_mm, contact_size=contact_size_mm,
                    grading=grading, size=size_mm)
    params["contact_angles_deg"] = [float(a) for a in contact_angles_deg]
    return _build("disk", params, _draw_disk, mesh_dir)


def _draw_disk_quarter(gmsh, diameter, contact_size, grading, size):
    occ = gmsh.model.occ
    r = diameter / 2.0
    c = occ.addPoint(0.0, 0.0, 0.0)
    a = occ.addPoint(r, 0.0, 0.0)
    b = occ.addPoint(0.0, r, 0.0)
    arc = occ.addCircleArc(a, c, b)
    on_x_axis = occ.addLine(c, a)
    on_y_axis = occ.addLine(b, c)
    s = occ.addPlaneSurface([occ.addCurveLoop([on_x_axis, arc, on_y_axis])])
    _name_groups(gmsh, {"disk": [s]},
                 {"surface": [arc], "sym_y": [on_x_axis], "sym_x": [on_y_axis]})
    _refine(gmsh, [(0.0, r)], contact_size, grading, size)


def disk_quarter(diameter_mm, contact_size_mm=0.01, grading=8.0, size_mm=1.0,
                 mesh_dir=None) -> FemMesh:
    """The quarter x >= 0, y >= 0 of a disk centred at the origin, refined at (0, R).

    For a disk between two plates, which is symmetric about both axes. Groups:
    surface ``disk``; curves ``surface`` (the arc), ``sym_x`` (on x = 0: u_x = 0),
    ``sym_y`` (on y = 0: u_y = 0).
    """
    params = _check(diameter=diameter_mm, contact_size=contact_size_mm,
                    grading=grading, size=size_mm)
    return _build("disk_quarter", params, _draw_disk_quarter, mesh_dir)


def _draw_disk_pair_half(gmsh, diameter, contact_size, grading, size):
    r = diameter / 2.0
    top, top_curves = _half_disk(gmsh, (0.0, r), r)
    bottom, bottom_curves = _half_disk(gmsh, (0.0, -r), r)
    _name_groups(gmsh, {"disk_top": [top], "disk_bottom": [bottom]}, {
        "top_upper": top_curves["upper"], "top_lower": top_curves["lower"],
        "bottom_upper": bottom_curves["upper"], "bottom_lower": bottom_curves["lower"],
        "sym_x": top_curves["axis"] + bottom_curves["axis"]})
    _refine(gmsh, [(0.0, 2 * r), (0.0, 0.0), (0.0, -2 * r)], contact_size, grading, size)


def disk_pair_half(diameter_mm, contact_size_mm=0.01, grading=8.0, size_mm=1.0,
                   mesh_dir=None) -> FemMesh:
    """The halves x >= 0 of two equal disks touching at the origin, one above the other.

    Centres (0, R) and (0, -R) are nodes. Groups: surfaces ``disk_top``, ``disk_bottom``;
    curves ``top_upper``, ``top_lower``, ``bottom_upper``, ``bottom_lower`` (quarter
    arcs) and ``sym_x`` (on x = 0).
    """
    params = _check(diameter=diameter_mm, contact_size=contact_size_mm,
                    grading=grading, size=size_mm)
    return _build("disk_pair_half", params, _draw_disk_pair_half, mesh_dir)


def _wall_outline(length, thickness, hinge_thickness, hinge_length, x0=0.0, y_mid=0.0):
    """Vertices of a wall from x0 to x0 + length with half necks at both ends.

    Returns the vertices (counter-clockwise) and the edge names: 'end_left',
    'end_right', 'face_top', 'face_bottom' (the full-thickness faces).
    """
    t, th, lh = thickness / 2.0, hinge_thickness / 2.0, hinge_length / 2.0
    x1, x2 = x0 + lh, x0 + length - lh
    xe = x0 + length
    xy = [(x0, y_mid - th), (x1, y_mid - th), (x1, y_mid - t), (x2, y_mid - t), (x2, y_mid - th),
          (xe, y_mid - th), (xe, y_mid + th), (x2, y_mid + th), (x2, y_mid + t), (x1, y_mid + t),
          (x1, y_mid + th), (x0, y_mid + th)]
    names = [None, None, "face_bottom", None, None, "end_right", None, None, "face_top", None,
             None, "end_left"]
    return xy, names


def _draw_wall(gmsh, length, thickness, hinge_thickness, hinge_length, size):
    xy, names = _wall_outline(length, thickness, hinge_thickness, hinge_length)
    s, curves = _polygon(gmsh, xy, names)
    _name_groups(gmsh, {"wall": [s]}, curves)
    _refine(gmsh, [], size, 1.0, size)


def wall_segment(length_mm=20.0, thickness_mm=2.0, hinge_thickness_mm=0.6, hinge_length_mm=3.0,
                 size_mm=None, mesh_dir=None) -> FemMesh:
    """A wall from node to node, x in [0, L], centred on y = 0, with half a hinge at each end.

    Each joint of the ring is a neck of thickness t_h and length L_h centred on
    the node, so each wall carries half a neck (length L_h/2) at each end.
    Groups: surface ``wall``; curves ``end_left``, ``end_right`` (the neck ends),
    ``face_top``, ``face_bottom``.
    """
    params = _check(length=length_mm, thickness=thickness_mm, hinge_thickness=hinge_thickness_mm,
                    hinge_length=hinge_length_mm)
    if hinge_thickness_mm >= thickness_mm or hinge_length_mm >= length_mm:
        raise GeometryError(f"the hinge ({hinge_thickness_mm} x {hinge_length_mm} mm) must be "
                            f"thinner and shorter than the wall ({thickness_mm} x {length_mm} mm)")
    params["size"] = float(size_mm or hinge_thickness_mm / 4.0)
    return _build("wall_segment", params, _draw_wall, mesh_dir)


def _draw_hinge(gmsh, stub_length, thickness, hinge_thickness, hinge_length, size):
    t, th, lh, ls = thickness / 2.0, hinge_thickness / 2.0, hinge_length / 2.0, stub_length
    xy = [(-lh - ls, -t), (-lh, -t), (-lh, -th), (lh, -th), (lh, -t), (lh + ls, -t),
          (lh + ls, t), (lh, t), (lh, th), (-lh, th), (-lh, t), (-lh - ls, t)]
    names = [None, None, "neck_bottom", None, None, "end", None, None, "neck_top", None, None,
             "clamp"]
    s, curves = _polygon(gmsh, xy, names)
    _name_groups(gmsh, {"hinge": [s]}, curves)
    f = gmsh.model.mesh.field
    box = f.add("Box")
    for k, v in {"VIn": size, "VOut": 4.0 * size, "XMin": -lh - th, "XMax": lh + th,
                 "YMin": -t, "YMax": t, "Thickness": 2.0 * th}.items():
        f.setNumber(box, k, v)
    f.setAsBackgroundMesh(box)


def hinge(thickness_mm=2.0, hinge_thickness_mm=0.6, hinge_length_mm=3.0, stub_length_mm=4.0,
          size_mm=None, mesh_dir=None) -> FemMesh:
    """A flexure hinge: a neck of t_h x L_h centred at the origin between two wall stubs.

    Groups: surface ``hinge``; curves ``clamp`` (left end), ``end`` (right end),
    ``neck_top``, ``neck_bottom``.
    """
    params = _check(thickness=thickness_mm, hinge_thickness=hinge_thickness_mm,
                    hinge_length=hinge_length_mm, stub_length=stub_length_mm)
    if hinge_thickness_mm >= thickness_mm:
        raise GeometryError(f"hinge_thickness {hinge_thickness_mm} mm must be below the wall "
                            f"thickness {thickness_mm} mm")
    params["size"] = float(size_mm or hinge_thickness_mm / 6.0)
    return _build("hinge", params, _draw_hinge, mesh_dir)


def _draw_disk_on_wall_half(gmsh, diameter, wall_length, wall_thickness, hinge_thickness,
                            hinge_length, contact_size, grading, size):
    r = diameter / 2.0
    top, disk_curves = _half_disk(gmsh, (0.0, r), r)
    xy, names = _wall_outline(wall_length, wall_thickness, hinge_thickness, hinge_length,
                              x0=-wall_length / 2.0, y_mid=-wall_thickness / 2.0)
    # keep the half x >= 0: vertices 3..8 of the outline plus three points on x = 0,
    # the middle one on the wall's centre-line
    t = wall_thickness
    half = [(0.0, -t)] + xy[3:9] + [(0.0, 0.0), (0.0, -t / 2.0)]
    half_names = ["wall_back"] + names[3:8] + ["wall_face", "sym_wall", "sym_wall"]
    wall, curves = _polygon(gmsh, half, half_names)
    _name_groups(gmsh, {"disk": [top], "wall": [wall]}, {
        "disk_upper": disk_curves["upper"], "disk_lower": disk_curves["lower"],
        "wall_face": curves["wall_face"], "wall_back": curves["wall_back"],
        "wall_end": curves["end_right"],
        "sym_x": disk_curves["axis"] + curves["sym_wall"]})
    _refine(gmsh, [(0.0, 2 * r), (0.0, 0.0)], contact_size, grading, size)


def disk_on_wall_half(diameter_mm, wall_length_mm=20.0, wall_thickness_mm=2.0,
                      hinge_thickness_mm=0.6, hinge_length_mm=3.0, contact_size_mm=0.01,
                      grading=8.0, size_mm=1.0, mesh_dir=None) -> FemMesh:
    """The half x >= 0 of a disk (centre (0, R)) on a wall segment whose face is y = 0.

    The wall spans x in [-L/2, L/2], y in [-t, 0], with half hinges at its ends;
    the disk's centre (0, R) and the point (0, -t/2) of the wall's centre-line are nodes.
    Groups: surfaces ``disk``, ``wall``; curves ``disk_upper``, ``disk_lower``,
    ``wall_face`` (y = 0), ``wall_back`` (y = -t), ``wall_end``, ``sym_x`` (x = 0).
    """
    params = _check(diameter=diameter_mm, wall_length=wall_length_mm,
                    wall_thickness=wall_thickness_mm, hinge_thickness=hinge_thickness_mm,
                    hinge_length=hinge_length_mm, contact_size=contact_size_mm,
                    grading=grading, size=size_mm)
    return _build("disk_on_wall_half", params, _draw_disk_on_wall_half, mesh_dir)


def _draw_plate(gmsh, width, thickness, size):
    s, curves = _polygon(gmsh, [(-width / 2, -thickness), (width / 2, -thickness),
                                (width / 2, 0.0), (-width / 2, 0.0)],
                         [None, None, "face", None])
    _name_groups(gmsh, {"plate": [s]}, curves)
    _refine(gmsh, [], size, 1.0, size)


def rigid_plate(width_mm=30.0, thickness_mm=2.0, size_mm=1.0, mesh_dir=None) -> FemMesh:
    """A plate x in [-w/2, w/2], y in [-t, 0]; its face y = 0 is the curve ``face``.

    The solver treats plates as rigid lines (:class:`multiscale.fem.contact.RigidPlate`);
    this mesh is for drawing them with the fields in ParaView.
    """
    params = _check(width=width_mm, thickness=thickness_mm, size=size_mm)
    return _build("rigid_plate", params, _draw_plate, mesh_dir)


def _draw_cell(gmsh, vertices, wall_thickness, hinge_thickness, hinge_length, centres, radii,
               contact_points, contact_size, grading, size):
    occ = gmsh.model.occ
    vertices = np.asarray(vertices)
    walls = []
    for i in range(len(vertices)):
        a, b = vertices[i], vertices[(i + 1) % len(vertices)]
        length = float(np.linalg.norm(b - a))
        xy, _ = _wall_outline(length, wall_thickness, hinge_thickness, hinge_length)
        angle = math.atan2(b[1] - a[1], b[0] - a[0])
        c, s = math.cos(angle), math.sin(angle)
        placed = [(a[0] + c * x - s * y, a[1] + s * x + c * y) for x, y in xy]
        surface, _ = _polygon(gmsh, placed, [None] * len(placed))
        walls.append((2, surface))
    disks = [occ.addDisk(x, y, 0.0, r, r) for (x, y), r in zip(centres, radii, strict=True)]
    joints = [occ.addDisk(x, y, 0.0, hinge_thickness / 2, hinge_thickness / 2)
              for x, y in vertices]
    frame, _ = occ.fuse(walls[:1], walls[1:] + [(2, j) for j in joints])
    occ.synchronize()
    frame_tags = [tag for _, tag in frame]
    frame_curves = [tag for _, tag in gmsh.model.getBoundary(frame, oriented=False)]
    surfaces = {"walls": frame_tags}
    curves = {"wall_surface": frame_curves}
    for k, tag in enumerate(disks):
        surfaces[f"disk_{k}"] = [tag]
        curves[f"disk_{k}_surface"] = [t for _, t in gmsh.model.getBoundary([(2, tag)],
                                                                             oriented=False)]
    _name_groups(gmsh, surfaces, curves)
    _refine(gmsh, [tuple(p) for p in contact_points], contact_size, grading, size)


def cell_with_disks(cell, centres_mm, diameters_mm, contact_points_mm=(), contact_size_mm=0.02,
                    grading=8.0, size_mm=1.5, mesh_dir=None) -> FemMesh:
    """One cell of the ring (its walls, with a neck at every corner) and its disks.

    Parameters
    ----------
    cell : multiscale.geometry.Cell
        Gives the wall centre-lines (``cell.wall_nodes``, shape (n, 2)) and the
        wall thickness; hinge necks of 0.6 x 3 mm (the design default).
    centres_mm : array (n_disks, 2)
    diameters_mm : array (n_disks,)
    contact_points_mm : array (n_contacts, 2)
        Where to refine (e.g. the contacts of a DEM packing).

    Groups: surfaces ``walls`` and ``disk_<k>``; curves ``wall_surface`` and
    ``disk_<k>_surface``.
    """
    vertices = np.asarray(cell.wall_nodes, dtype=float)
    centres = np.asarray(centres_mm, dtype=float).reshape(-1, 2)
    radii = np.asarray(diameters_mm, dtype=float).reshape(-1) / 2.0
    if len(centres) != len(radii) or np.any(~np.isfinite(radii)) or np.any(radii <= 0):
        raise GeometryError(f"need one positive diameter per centre, got {len(radii)} "
                            f"diameters for {len(centres)} centres")
    params = {"vertices": vertices.round(9).tolist(),
              "wall_thickness": float(cell.wall_thickness), "hinge_thickness": 0.6,
              "hinge_length": 3.0, "centres": centres.round(9).tolist(),
              "radii": radii.round(9).tolist(),
              "contact_points": np.asarray(contact_points_mm, float).reshape(-1, 2).tolist(),
              **_check(contact_size=contact_size_mm, grading=grading, size=size_mm)}
    return _build("cell_with_disks", params, _draw_cell, mesh_dir)
