"""Meshes of the parts, made with gmsh's OpenCASCADE kernel (DESIGN.md section 5).

Each recipe builds one geometry from points, lines and circle arcs, names every
boundary that a condition or a contact uses as a physical group, refines the
mesh at the contact points with a Distance + Threshold size field, writes the
mesh (``.msh`` 4.1) and reads it back through meshio into a
:class:`skfem.MeshTri` whose ``boundaries`` and ``subdomains`` carry the names.

Walls and hinges are drawn from the one outline of :mod:`multiscale.geometry.hinge`
(:meth:`~multiscale.geometry.Hinge.wall_outline`, :meth:`~multiscale.geometry.Hinge.end_outline`),
the outline the printed parts have (:mod:`multiscale.export`).

Cache
-----
A mesh is keyed by its recipe and parameters (a hash of both, with
:data:`RECIPE_VERSION` and the recipe's revision): with a ``mesh_dir`` (an argument,
or the environment variable ``MULTISCALE_MESH_DIR``),
``<mesh_dir>/reference/<name>.msh`` (small meshes committed for the tests) is looked
up first, then ``<mesh_dir>/cache/<name>.msh``, and new meshes go to the latter.
Without one, meshes are cached under the user's cache directory
(:func:`mesh_cache_dir`), never in the working directory. gmsh runs only when no
file exists.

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

from multiscale._validate import disk_arrays, positive, positive_length
from multiscale.errors import GeometryError, ParameterError
from multiscale.geometry import Hinge, Outline, default_hinge
from multiscale.io.json import write_json_atomic

__all__ = [
    "RECIPE_VERSION",
    "FemMesh",
    "mesh_cache_dir",
    "disk",
    "disk_quarter",
    "disk_pair_half",
    "disk_on_wall_half",
    "wall_segment",
    "hinge",
    "rigid_plate",
    "cell_with_disks",
    "ring_sector",
    "ring_with_disks",
    "sector_cut_pairs",
]

log = logging.getLogger(__name__)

#: Bump when every recipe changes, so cached meshes are rebuilt.
RECIPE_VERSION = 1
#: Revision of single recipes (bump one when it changes; absent: 0).
_REVISIONS = {"hinge": 2, "wall_segment": 2, "disk_on_wall_half": 2, "cell_with_disks": 2}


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


def mesh_cache_dir() -> Path:
    """Where meshes are cached: ``meshes/`` under ``$MULTISCALE_CACHE_DIR``, else under
    ``$XDG_CACHE_HOME/multiscale``, else under ``~/.cache/multiscale``."""
    root = os.environ.get("MULTISCALE_CACHE_DIR")
    if not root:
        xdg = os.environ.get("XDG_CACHE_HOME")
        root = Path(xdg) / "multiscale" if xdg else Path.home() / ".cache" / "multiscale"
    return Path(root) / "meshes"


def _record(recipe: str, parameters: dict) -> dict:
    out = {"recipe": recipe, "version": RECIPE_VERSION, "parameters": parameters}
    if recipe in _REVISIONS:
        out["revision"] = _REVISIONS[recipe]
    return out


def _key(recipe: str, parameters: dict) -> str:
    text = json.dumps(_record(recipe, parameters), sort_keys=True)
    return f"{recipe}-{hashlib.sha1(text.encode()).hexdigest()[:12]}"


def _folders(mesh_dir) -> tuple[list[Path], Path]:
    """The folders to look in, and the one new meshes go to."""
    if mesh_dir is None and os.environ.get("MULTISCALE_MESH_DIR"):
        mesh_dir = os.environ["MULTISCALE_MESH_DIR"]
    if mesh_dir is None:
        cache = mesh_cache_dir()
        return [cache], cache
    root = Path(mesh_dir)
    return [root / "reference", root / "cache"], root / "cache"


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
    folders, cache = _folders(mesh_dir)
    for folder in folders:
        path = folder / name
        if path.exists():
            log.debug("mesh %s from %s", recipe, path)
            return _read(path, recipe, parameters)
    path = cache / name
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ParameterError(f"cannot create the mesh cache {str(path.parent)!r}: "
                             f"{exc.strerror or exc}; set MULTISCALE_CACHE_DIR to a writable "
                             "directory") from None
    log.info("meshing %s with gmsh -> %s", recipe, path)
    with _gmsh(recipe) as gmsh:
        draw(gmsh, **parameters)
        gmsh.model.mesh.generate(2)
        tmp = path.with_suffix(f".{os.getpid()}.msh")
        gmsh.write(str(tmp))
    os.chmod(tmp, 0o644)
    os.replace(tmp, path)
    write_json_atomic(path.with_suffix(".json"), _record(recipe, parameters))
    return _read(path, recipe, parameters)


# ----------------------------------------------------------------- helpers
def _point_distance(gmsh, points_xy) -> int:
    """A MathEval field: the distance to the nearest of the points, as a formula (the
    points need not be entities of the geometry)."""
    f = gmsh.model.mesh.field
    terms = [f"Sqrt((x-({float(x)!r}))^2+(y-({float(y)!r}))^2)" for x, y in points_xy]
    formula = terms[0]
    for term in terms[1:]:
        formula = f"Min({formula},{term})"
    distance = f.add("MathEval")
    f.setString(distance, "F", formula)
    return distance


def _threshold(gmsh, distance, size_min, size_max, dist_min, dist_max) -> int:
    """A Threshold field on ``distance``: ``size_min`` within ``dist_min``, ``size_max``
    beyond ``dist_max``, linear between."""
    f = gmsh.model.mesh.field
    threshold = f.add("Threshold")
    f.setNumber(threshold, "InField", distance)
    f.setNumber(threshold, "SizeMin", size_min)
    f.setNumber(threshold, "SizeMax", size_max)
    f.setNumber(threshold, "DistMin", dist_min)
    f.setNumber(threshold, "DistMax", dist_max)
    return threshold


def _refine(gmsh, points_xy, contact_size, grading, size):
    """Distance + Threshold fields: ``contact_size`` near the points, ``d / grading`` at a
    distance d, ``size`` far away."""
    if points_xy:
        gmsh.model.mesh.field.setAsBackgroundMesh(
            _contact_field(gmsh, points_xy, contact_size, grading, size)[0])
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


def _check(**values):
    """Lengths in mm (and ``grading``, a pure number), each finite and > 0."""
    return {k: positive(k, v, "" if k == "grading" else "mm", GeometryError)
            for k, v in values.items()}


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


def _outline(gmsh, outline: Outline, groups: dict[str, tuple[str, ...]]):
    """The surface of ``outline`` and its curves by group: ``groups[g]`` lists the outline's
    boundary names that make group ``g``."""
    surface, named = outline.to_occ(gmsh.model.occ)
    return surface, {g: [t for n in names for t in named.get(n, [])]
                     for g, names in groups.items()}


def _hinge(hinge: Hinge | None, wall_thickness: float) -> Hinge:
    """``hinge`` (default: the design's, :func:`multiscale.geometry.default_hinge`), checked
    against the wall it is cut in."""
    hinge = default_hinge() if hinge is None else hinge
    if hinge.thickness_mm > wall_thickness:
        raise GeometryError(f"the hinge's neck ({hinge.thickness_mm:g} mm) is thicker than the "
                            f"wall ({wall_thickness:g} mm); use a neck <= the wall thickness")
    return hinge


def _hinge_parameters(hinge: Hinge) -> dict:
    return {k: float(v) for k, v in hinge.to_dict().items()}


def _draw_wall(gmsh, length, thickness, hinge, size):
    outline = Hinge(**hinge).wall_outline(thickness, length)
    s, curves = _outline(gmsh, outline, {
        "end_left": ("node_start",), "end_right": ("node_end",),
        "face_top": ("face_top",), "face_bottom": ("face_bottom",),
        "neck_top": ("neck_top",), "neck_bottom": ("neck_bottom",)})
    _name_groups(gmsh, {"wall": [s]}, curves)
    _refine(gmsh, [], size, 1.0, size)


def wall_segment(length_mm=20.0, thickness_mm=2.0, hinge: Hinge | None = None, size_mm=None,
                 mesh_dir=None) -> FemMesh:
    """A wall from node to node, x in [0, L], centred on y = 0, with a hinge at each end.

    The wall as printed (:meth:`multiscale.geometry.Hinge.wall_outline`): full
    thickness at the nodes, a filleted neck ``hinge.offset_mm`` from each.
    Groups: surface ``wall``; curves ``end_left``, ``end_right`` (the ends at the
    nodes), ``face_top``, ``face_bottom`` (the full faces between the notches),
    ``neck_top``, ``neck_bottom`` (the notches).
    """
    params = _check(length=length_mm, thickness=thickness_mm)
    hinge = _hinge(hinge, params["thickness"])
    hinge.wall_outline(params["thickness"], params["length"])  # raises if too short
    params["hinge"] = _hinge_parameters(hinge)
    params["size"] = float(size_mm or hinge.thickness_mm / 4.0)
    return _build("wall_segment", params, _draw_wall, mesh_dir)


def _draw_hinge(gmsh, thickness, hinge, stub_length, size):
    hinge = Hinge(**hinge)
    centre = hinge.neck_centre(thickness)
    outline = hinge.end_outline(thickness, hinge.notch_end(thickness) + stub_length).mapped(
        np.eye(2), (-centre, 0.0))
    s, curves = _outline(gmsh, outline, {
        "clamp": ("node",), "end": ("cut",), "neck_top": ("neck_top",),
        "neck_bottom": ("neck_bottom",)})
    _name_groups(gmsh, {"hinge": [s]}, curves)
    half = hinge.notch_length(thickness) / 2.0
    f = gmsh.model.mesh.field
    box = f.add("Box")
    t = thickness / 2.0
    for k, v in {"VIn": size, "VOut": 4.0 * size, "XMin": -half - hinge.thickness_mm / 2.0,
                 "XMax": half + hinge.thickness_mm / 2.0, "YMin": -t, "YMax": t,
                 "Thickness": hinge.thickness_mm}.items():
        f.setNumber(box, k, v)
    f.setAsBackgroundMesh(box)


def hinge(thickness_mm=2.0, hinge: Hinge | None = None, stub_length_mm=4.0, size_mm=None,
          mesh_dir=None) -> FemMesh:
    """One flexure hinge as printed: the end of a wall of thickness ``thickness_mm``.

    The outline of :meth:`multiscale.geometry.Hinge.end_outline` from the node to
    ``stub_length_mm`` past the notch, moved so that the neck's centre is the origin
    (the node at x = -neck centre). Groups: surface ``hinge``; curves ``clamp`` (the
    end at the node, where the hub holds it), ``end`` (the wall's cut end),
    ``neck_top``, ``neck_bottom`` (the notches).
    """
    params = _check(thickness=thickness_mm, stub_length=stub_length_mm)
    hinge = _hinge(hinge, params["thickness"])
    params["hinge"] = _hinge_parameters(hinge)
    params["size"] = float(size_mm or hinge.thickness_mm / 6.0)
    return _build("hinge", params, _draw_hinge, mesh_dir)


def _draw_disk_on_wall_half(gmsh, diameter, wall_length, wall_thickness, hinge, contact_size,
                            grading, size):
    r = diameter / 2.0
    top, disk_curves = _half_disk(gmsh, (0.0, r), r)
    # the wall's right half: its end outline from the node (x = L/2) to the middle
    # (x = 0), its face on y = 0; the middle's cut is split at the centre-line y = -t/2
    t = wall_thickness
    outline = Hinge(**hinge).end_outline(t, wall_length / 2.0).mapped(
        np.diag([-1.0, 1.0]), (wall_length / 2.0, -t / 2.0))
    wall, curves = _outline(gmsh, outline, {
        "wall_face": ("face_top",), "wall_back": ("face_bottom",), "wall_end": ("node",),
        "sym_wall": ("cut",)})
    _name_groups(gmsh, {"disk": [top], "wall": [wall]}, {
        "disk_upper": disk_curves["upper"], "disk_lower": disk_curves["lower"],
        "wall_face": curves["wall_face"], "wall_back": curves["wall_back"],
        "wall_end": curves["wall_end"],
        "sym_x": disk_curves["axis"] + curves["sym_wall"]})
    _refine(gmsh, [(0.0, 2 * r), (0.0, 0.0)], contact_size, grading, size)


def disk_on_wall_half(diameter_mm, wall_length_mm=20.0, wall_thickness_mm=2.0,
                      hinge: Hinge | None = None, contact_size_mm=0.01, grading=8.0,
                      size_mm=1.0, mesh_dir=None) -> FemMesh:
    """The half x >= 0 of a disk (centre (0, R)) on a wall segment whose face is y = 0.

    The wall spans x in [-L/2, L/2], y in [-t, 0], with a hinge at each end (as printed);
    the disk's centre (0, R) and the point (0, -t/2) of the wall's centre-line are nodes.
    Groups: surfaces ``disk``, ``wall``; curves ``disk_upper``, ``disk_lower``,
    ``wall_face`` (y = 0, up to the notch), ``wall_back`` (y = -t, up to the notch),
    ``wall_end`` (at the node), ``sym_x`` (x = 0).
    """
    params = _check(diameter=diameter_mm, wall_length=wall_length_mm,
                    wall_thickness=wall_thickness_mm, contact_size=contact_size_mm,
                    grading=grading, size=size_mm)
    hinge = _hinge(hinge, params["wall_thickness"])
    hinge.wall_outline(params["wall_thickness"], params["wall_length"])  # raises if too short
    params["hinge"] = _hinge_parameters(hinge)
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


def _cell_sizes(gmsh, frame_curves, vertices, wall_thickness, hinge, wall_size, hinge_size,
                contact_fields, size, grading):
    """The background size of the cell: the smallest of the contact refinement, ``wall_size``
    within a wall thickness of the walls' faces and ``hinge_size`` around every neck."""
    f = gmsh.model.mesh.field
    t = wall_thickness
    fields = list(contact_fields)
    if wall_size is not None:
        distance = f.add("Distance")
        f.setNumbers(distance, "CurvesList", frame_curves)
        f.setNumber(distance, "Sampling", 400)
        fields.append(_threshold(gmsh, distance, wall_size, size, t, t + grading * size))
    if hinge_size is not None:
        necks = []
        for i in range(len(vertices)):
            a, b = vertices[i], vertices[(i + 1) % len(vertices)]
            d = (b - a) / np.linalg.norm(b - a)
            x = hinge.neck_centre(t)
            necks += [a + x * d, b - x * d]
        reach = hinge.notch_length(t) / 2.0 + t
        fields.append(_threshold(gmsh, _point_distance(gmsh, necks), hinge_size, size, reach,
                                 reach + grading * size))
    if not fields:
        gmsh.option.setNumber("Mesh.MeshSizeMax", size)
        return
    smallest = f.add("Min")
    f.setNumbers(smallest, "FieldsList", fields)
    f.setAsBackgroundMesh(smallest)


def _contact_field(gmsh, points_xy, contact_size, grading, size):
    """The Threshold field of :func:`_refine` (none without points)."""
    if not points_xy:
        return []
    return [_threshold(gmsh, _point_distance(gmsh, points_xy), contact_size, size,
                       grading * contact_size, grading * size)]


def _half_plane(gmsh, point, direction, reach):
    """A square of side 2 ``reach`` on the left of the line through ``point`` along
    ``direction`` (the side its normal (-d_y, d_x) points to)."""
    d = np.asarray(direction, float) / np.linalg.norm(direction)
    n = np.array([-d[1], d[0]])
    p = np.asarray(point, float)
    corners = [p - reach * d, p + reach * d, p + reach * d + 2 * reach * n,
               p - reach * d + 2 * reach * n]
    return _polygon(gmsh, [tuple(c) for c in corners], [None] * 4)[0]


def _cell_frame(gmsh, vertices, wall_thickness, hinge: Hinge, centres, radii):
    """A cell's walls (each with its necks) fused with a hub at every vertex, and its
    disks: ``(frame, disk tags)``."""
    occ = gmsh.model.occ
    walls = []
    for i in range(len(vertices)):
        a, b = vertices[i], vertices[(i + 1) % len(vertices)]
        outline = hinge.wall_outline(wall_thickness, float(np.linalg.norm(b - a)))
        walls.append((2, outline.placed(a, b).to_occ(occ)[0]))
    disks = [occ.addDisk(x, y, 0.0, r, r) for (x, y), r in zip(centres, radii, strict=True)]
    w = wall_thickness / 2.0
    hubs = [(2, occ.addDisk(x, y, 0.0, w, w)) for x, y in vertices]
    frame, _ = occ.fuse(walls[:1], walls[1:] + hubs)
    return frame, disks


def _draw_cell(gmsh, vertices, wall_thickness, hinge, centres, radii, contact_points,
               contact_size, grading, size, wall_size=None, hinge_size=None, mirror=None):
    occ = gmsh.model.occ
    vertices = np.asarray(vertices)
    hinge = Hinge(**hinge)
    frame, disks = _cell_frame(gmsh, vertices, wall_thickness, hinge, centres, radii)
    kept = {k: [tag] for k, tag in enumerate(disks)}
    if mirror is not None:  # keep the half on the left of the axis
        reach = 4.0 * float(np.ptp(vertices, axis=0).max()) + 4.0 * float(np.abs(vertices).max())
        box = _half_plane(gmsh, mirror["point"], mirror["direction"], reach)
        frame, _ = occ.intersect(frame, [(2, box)], removeTool=False)
        for k, tag in enumerate(disks):
            part, _ = occ.intersect([(2, tag)], [(2, box)], removeTool=False)
            kept[k] = [t for _, t in part]
        occ.remove([(2, box)], recursive=True)
    occ.synchronize()
    frame_tags = [tag for _, tag in frame]
    frame_curves = [tag for _, tag in gmsh.model.getBoundary(frame, oriented=False)]
    surfaces = {"walls": frame_tags}
    curves = {"wall_surface": frame_curves}
    axis = []
    for k, tags in kept.items():
        if not tags:
            continue
        surfaces[f"disk_{k}"] = tags
        curves[f"disk_{k}_surface"] = [t for _, t in gmsh.model.getBoundary(
            [(2, tag) for tag in tags], oriented=False)]
    if mirror is not None:  # the curves on the axis are inside the mirrored whole
        p = np.asarray(mirror["point"], float)
        d = np.asarray(mirror["direction"], float) / np.linalg.norm(mirror["direction"])
        for name in list(curves):
            off = [np.asarray(occ.getCenterOfMass(1, t))[:2] - p for t in curves[name]]
            on_axis = [t for t, o in zip(curves[name], off, strict=True)
                       if abs(d[0] * o[1] - d[1] * o[0]) < 1e-7]
            axis += on_axis
            curves[name] = [t for t in curves[name] if t not in on_axis]
        curves["axis"] = sorted(set(axis))
    _name_groups(gmsh, surfaces, curves)
    points = [tuple(p) for p in contact_points]
    if wall_size is None and hinge_size is None:
        _refine(gmsh, points, contact_size, grading, size)
        return
    _cell_sizes(gmsh, frame_curves, vertices, wall_thickness, hinge, wall_size, hinge_size,
                _contact_field(gmsh, points, contact_size, grading, size), size, grading)


def cell_with_disks(cell, centres_mm, diameters_mm, contact_points_mm=(), hinge: Hinge | None
                    = None, contact_size_mm=0.02, grading=8.0, size_mm=1.5,
                    mesh_dir=None, wall_size_mm=None, hinge_size_mm=None,
                    mirror_axis=None) -> FemMesh:
    """One cell of the ring (its walls, with a hinge at both ends of each) and its disks.

    Parameters
    ----------
    cell : multiscale.geometry.Cell
        Gives the wall centre-lines (``cell.wall_nodes``, shape (n, 2)) and the
        wall thickness.
    centres_mm : array (n_disks, 2)
    diameters_mm : array (n_disks,)
    contact_points_mm : array (n_contacts, 2)
        Where to refine (e.g. the contacts of a DEM packing).
    hinge : Hinge
        The ring's (:attr:`multiscale.geometry.Ring.hinge`); default: the design's.
    wall_size_mm, hinge_size_mm : float, optional
        Element size within a wall thickness of the walls' faces, and around every
        neck (a wall bends: a few elements across it). Default: ``size_mm`` alone.
    mirror_axis : (point (2,), direction (2,)), optional
        Make the mesh mirror-symmetric about this line: the half on the left of it is
        meshed and reflected (:func:`multiscale.fem._mirror.mirrored`), so that a
        symmetric problem has a symmetric discrete solution. The cell and the disks
        must be symmetric about it.

    Groups: surfaces ``walls`` and ``disk_<k>``; curves ``wall_surface`` and
    ``disk_<k>_surface``.
    """
    vertices = np.asarray(cell.wall_nodes, dtype=float)
    centres, diameters = disk_arrays(centres_mm, diameters_mm, GeometryError)
    radii = diameters / 2.0
    t = float(cell.wall_thickness)
    hinge = _hinge(hinge, positive_length("wall_thickness", t, GeometryError))
    lengths = np.linalg.norm(np.roll(vertices, -1, axis=0) - vertices, axis=1)
    hinge.wall_outline(t, float(lengths.min()))  # raises if a wall is too short
    params = {"vertices": vertices.round(9).tolist(), "wall_thickness": t,
              "hinge": _hinge_parameters(hinge), "centres": centres.round(9).tolist(),
              "radii": radii.round(9).tolist(),
              "contact_points": np.asarray(contact_points_mm, float).reshape(-1, 2).tolist(),
              **_check(contact_size=contact_size_mm, grading=grading, size=size_mm)}
    for name, value in (("wall_size", wall_size_mm), ("hinge_size", hinge_size_mm)):
        if value is not None:  # absent keys keep the cache keys of meshes made without them
            params.update(_check(**{name: value}))
    if mirror_axis is None:
        return _build("cell_with_disks", params, _draw_cell, mesh_dir)
    from multiscale.fem._mirror import check_symmetric, mirrored

    point, direction = (np.asarray(v, float).reshape(2) for v in mirror_axis)
    partners = check_symmetric(vertices, centres, radii, point, direction)
    params["mirror"] = {"point": point.tolist(), "direction": direction.tolist()}
    return mirrored(_build("cell_with_disks", params, _draw_cell, mesh_dir), point, direction,
                    partners)


# ------------------------------------------------------------ the ring (issue 14)
def _on_line(gmsh, dim, tag, direction, tol=1e-5) -> bool:
    """Whether entity (dim, tag) lies on the line through the origin along ``direction``
    (its centre of mass and its bounding box's corners, which OCC pads by 1e-7, within
    ``tol`` mm of it)."""
    d = np.asarray(direction, float) / np.linalg.norm(direction)
    x0, y0, _, x1, y1, _ = gmsh.model.getBoundingBox(dim, tag)
    com = np.asarray(gmsh.model.occ.getCenterOfMass(dim, tag))[:2]
    points = [com, (x0, y0), (x1, y1)]
    return all(abs(d[0] * p[1] - d[1] * p[0]) < tol for p in points)


def _draw_ring_sector(gmsh, vertices, wall_thickness, hinge, centres, radii, contact_points,
                      contact_size, grading, size, wall_size, hinge_size, half_angle):
    """Cell 0's walls (as :func:`_draw_cell`) and disks cut to the wedge between the ray
    at angle 0 (the radial wall 0's centre-line) and the cell's axis at ``half_angle``."""
    occ = gmsh.model.occ
    vertices = np.asarray(vertices)
    hinge = Hinge(**hinge)
    frame, disks = _cell_frame(gmsh, vertices, wall_thickness, hinge, centres, radii)
    axis = np.array([math.cos(half_angle), math.sin(half_angle)])
    reach = 4.0 * float(np.abs(vertices).max())
    boxes = [_half_plane(gmsh, (0.0, 0.0), (1.0, 0.0), reach),
             _half_plane(gmsh, (0.0, 0.0), -axis, reach)]
    kept = {k: [(2, tag)] for k, tag in enumerate(disks)}
    for box in boxes:
        frame, _ = occ.intersect(frame, [(2, box)], removeTool=False)
        for k in kept:
            kept[k], _ = occ.intersect(kept[k], [(2, box)], removeTool=False)
    occ.remove([(2, box) for box in boxes], recursive=True)
    occ.synchronize()
    frame_curves = [tag for _, tag in gmsh.model.getBoundary(frame, oriented=False)]
    surfaces = {"walls": [tag for _, tag in frame]}
    curves = {"wall_surface": frame_curves}
    for k, parts in kept.items():
        surfaces[f"disk_{k}"] = [tag for _, tag in parts]
        curves[f"disk_{k}_surface"] = [t for _, t in gmsh.model.getBoundary(parts,
                                                                            oriented=False)]
    cut, on_axis = [], []
    for name in list(curves):
        cut += [t for t in curves[name] if _on_line(gmsh, 1, t, (1.0, 0.0))]
        on_axis += [t for t in curves[name] if _on_line(gmsh, 1, t, axis)]
        curves[name] = [t for t in curves[name] if t not in cut and t not in on_axis]
    curves["cut"], curves["axis"] = sorted(set(cut)), sorted(set(on_axis))
    _name_groups(gmsh, surfaces, curves)
    _cell_sizes(gmsh, frame_curves, vertices, wall_thickness, hinge, wall_size, hinge_size,
                _contact_field(gmsh, [tuple(p) for p in contact_points], contact_size, grading,
                               size), size, grading)


def ring_sector(ring, centres_mm=(), diameters_mm=(), contact_points_mm=(),
                contact_size_mm=0.1, grading=4.0, size_mm=2.0, wall_size_mm=1.0,
                hinge_size_mm=0.25, mesh_dir=None) -> FemMesh:
    """One sector of the ring: cell 0 between the centre-lines of its two radial walls.

    The ring's walls (:class:`multiscale.geometry.Ring`: the outlines of
    :meth:`~multiscale.geometry.Hinge.wall_outline` with the hubs, as printed and as
    :func:`cell_with_disks` draws them) cut along the rays at angles 0 and 2 pi / n
    (through the radial walls' centre-lines and hubs), with cell 0's disks. The half
    between the ray at 0 and the cell's axis (angle pi / n) is meshed and reflected
    (:func:`multiscale.fem._mirror.mirrored`), so the two cuts carry nodes at the same
    radii: a rotation by 2 pi / n maps the cut at 0 onto the other, node on node
    (:func:`ring_with_disks` tiles the sectors into the ring; a cyclic condition ties
    the two cuts). The neighbours' wall ends that reach across a ray within a hub (by
    at most t/2 (1/cos(pi/n) - 1) past the hub's circle) are left out.

    Groups: surfaces ``walls``, ``disk_<k>``; curves ``wall_surface``,
    ``disk_<k>_surface`` and ``cut`` (both rays).
    """
    vertices = np.asarray(ring.nodes[list(ring.cell_nodes[0])], dtype=float)
    centres, diameters = disk_arrays(centres_mm, diameters_mm, GeometryError)
    radii = diameters / 2.0
    t = float(ring.wall_thickness)
    hinge = _hinge(ring.hinge, t)
    half_angle = math.pi / ring.n_cells
    params = {"vertices": vertices.round(9).tolist(), "wall_thickness": t,
              "hinge": _hinge_parameters(hinge), "centres": centres.round(9).tolist(),
              "radii": radii.round(9).tolist(),
              "contact_points": np.asarray(contact_points_mm, float).reshape(-1, 2).tolist(),
              **_check(contact_size=contact_size_mm, grading=grading, size=size_mm,
                       wall_size=wall_size_mm, hinge_size=hinge_size_mm),
              "half_angle": half_angle}
    from multiscale.fem._mirror import check_symmetric, mirrored

    direction = np.array([math.cos(half_angle), math.sin(half_angle)])
    partners = (check_symmetric(vertices, centres, radii, np.zeros(2), direction)
                if len(radii) else np.zeros(0, dtype=int))
    half = _build("ring_sector", params, _draw_ring_sector, mesh_dir)
    return mirrored(half, np.zeros(2), direction, partners)


#: Nodes closer than this (mm) are one node when sectors are tiled.
_TILE_TOL = 1e-6


def _cut_pairs(points, angle) -> tuple[np.ndarray, np.ndarray]:
    """The nodes on the ray at 0 and their images on the ray at ``angle`` (rotated)."""
    on_first = (np.abs(points[:, 1]) < _TILE_TOL) & (points[:, 0] > 0.0)
    d = np.array([math.cos(angle), math.sin(angle)])
    on_second = (np.abs(d[0] * points[:, 1] - d[1] * points[:, 0]) < _TILE_TOL) & \
        (points @ d > 0.0)
    first, second = np.flatnonzero(on_first), np.flatnonzero(on_second)
    rotation = np.array([[d[0], -d[1]], [d[1], d[0]]])
    image = points[first] @ rotation.T
    distance = np.linalg.norm(image[:, None] - points[second][None], axis=2)
    match = np.argmin(distance, axis=1)
    if len(first) != len(second) or np.any(distance[np.arange(len(first)), match] > 1e-5):
        raise RuntimeError("the sector's two cuts do not carry matching nodes")  # a bug
    return first, second[match]


def sector_cut_pairs(sector: FemMesh, n_sectors: int) -> tuple[np.ndarray, np.ndarray]:
    """``(first, second)``: the nodes of ``sector``'s cut at angle 0 and, for each, the
    node of the cut at 2 pi / n_sectors that the rotation maps it onto."""
    return _cut_pairs(sector.points, 2.0 * math.pi / n_sectors)


def ring_with_disks(ring, centres_mm=(), diameters_mm=(), contact_points_mm=(),
                    contact_size_mm=0.1, grading=4.0, size_mm=2.0, wall_size_mm=1.0,
                    hinge_size_mm=0.25, mesh_dir=None) -> FemMesh:
    """The whole ring: ``n_cells`` rotated copies of :func:`ring_sector` (cell 0's disks
    in every cell), the nodes of the cuts shared by neighbouring sectors.

    Groups: surfaces ``walls``, ``disk_<c m + k>`` (disk k of cell c, m disks a cell);
    curves ``wall_surface`` (the inner and outer boundary and every cell's loop) and
    ``disk_<c m + k>_surface``.
    """
    from skfem import MeshTri

    sector = ring_sector(ring, centres_mm, diameters_mm, contact_points_mm, contact_size_mm,
                         grading, size_mm, wall_size_mm, hinge_size_mm, mesh_dir)
    n = ring.n_cells
    angle = 2.0 * math.pi / n
    points, t = sector.points, sector.mesh.t
    first, second = _cut_pairs(points, angle)
    own = np.setdiff1d(np.arange(len(points)), second)  # every node but the second cut's
    m = len(own)
    local = np.full(len(points), -1)
    local[own] = np.arange(m)
    maps, blocks = [], []
    for c in range(n):
        index = c * m + local
        index[second] = ((c + 1) % n) * m + local[first]
        maps.append(index)
        a = c * angle
        rotation = np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])
        blocks.append(points[own] @ rotation.T)
    whole_points = np.vstack(blocks).T
    triangles = np.hstack([index[t] for index in maps])
    whole = MeshTri(whole_points, triangles, sort_t=False)
    disks = sorted(int(k[5:]) for k in sector.mesh.subdomains if k.startswith("disk_"))
    n_disks = len(disks)
    n_el = t.shape[1]
    subdomains: dict[str, list] = {"walls": []}
    for c in range(n):
        subdomains["walls"].append(sector.elements("walls") + c * n_el)
        for k in disks:
            subdomains[f"disk_{c * n_disks + k}"] = [sector.elements(f"disk_{k}") + c * n_el]
    facet_of = {tuple(sorted(f)): i for i, f in enumerate(whole.facets.T)}
    boundaries: dict[str, list] = {"wall_surface": []}
    for c, index in enumerate(maps):
        boundaries["wall_surface"].append(
            [facet_of[tuple(sorted(e))] for e in index[sector.edges("wall_surface")]])
        for k in disks:
            boundaries[f"disk_{c * n_disks + k}_surface"] = [
                [facet_of[tuple(sorted(e))] for e in index[sector.edges(f"disk_{k}_surface")]]]
    whole = MeshTri(whole_points, triangles, sort_t=False,
                    _boundaries={k: np.unique(np.concatenate(v)).astype(np.int64)
                                 for k, v in boundaries.items()},
                    _subdomains={k: np.unique(np.concatenate(v)).astype(np.int64)
                                 for k, v in subdomains.items()})
    return FemMesh(mesh=whole, recipe="ring_with_disks", parameters=sector.parameters,
                   path=sector.path)
