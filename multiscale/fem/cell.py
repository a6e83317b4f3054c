r"""One cell of the ring with its disks, all deformable, in contact (issue 14).

The reference that the ring DEM's cell is checked against (DESIGN.md section 5):

- **Bodies**: the cell's walls as printed (:func:`multiscale.fem.meshing.cell_with_disks`:
  the wall outlines with a flexure hinge at both ends of every wall, fused with a hub
  at every node) and its disks at given positions (a DEM packing, or one disk), plane
  stress (:class:`~multiscale.fem.materials.Material`, PLA E = 3500 MPa, nu = 0.35 by
  default), linear elasticity (rotations stay below a few 1e-2 rad at the ring's
  pressures).
- **Contacts**: penalty contact (:mod:`multiscale.fem.contact`, node to segment),
  frictionless by default, Coulomb penalty friction with ``CellSetup(friction=mu)``
  (the same condensed iteration, :mod:`multiscale.fem._condensed_friction`); every disk
  with every disk it can reach and with the walls; the disk is the slave (its boundary
  is refined at the contacts), and only the parts of two bodies within ``reach_mm`` of
  each other are searched (:meth:`~multiscale.fem.contact.NodeToSegment.near`).
- **Disks' rotation**: frictionless disks are free to turn about their centres (a
  zero-energy mode); one linear constraint per disk holds it
  (:func:`_rotation_rows`, spring ``rotation_stiffness`` E h, in forces and tangent).
  It works only against a rotation the contacts do not drive: x100 on it changes the
  answer by < 1e-4 (tests/fem/test_cell.py). With friction the contacts do drive the
  disks' rotation, and the constraint resists it (docs/fem.md, "Coulomb penalty
  friction", for what that changes).
- **Iteration**: :data:`CELL_OPTIONS`, the condensed contact method of
  :func:`multiscale.fem.solver.solve` (:mod:`multiscale.fem._condensed`): the bodies'
  stiffness factorised once per ramp, each iteration the contact problem of the
  linearised gaps solved exactly on the contact nodes, the disks' free translations as
  unknowns of that small problem; the criterion is on the full residual, so the
  converged state is that of the penalty problem. With friction the small problem has
  the nodes' slips as well, solved by a Tresca-to-Coulomb fixed point.
- **Loads** (the cell's loads in the ring):

  * ``pressure``: a uniform pressure P (MPa) on the outer face of the outer wall
    (the face between the outer wall's two end hubs, notches and middle hubs
    included; a dead load on the reference face, force per node P h l / 2 from each
    edge), the four corner hubs (where the radial walls meet the inner and the outer
    wall) held fixed, as in the ring's symmetric state, where the corners of a cell
    move with the whole ring's radial contraction but not relative to each other in
    a way that loads one cell more than its neighbours; the outer wall's middle hubs
    are free. The load's work-conjugate displacement is the outer wall's mean inward
    displacement, the area the face sweeps over its length.
  * ``shear``: the outer wall's two end hubs translated by s along the cell's
    tangent (perpendicular to its symmetry axis, counter-clockwise positive), the
    inner wall's two end hubs fixed, optionally at a pressure held on the outer face;
    the shear force is the reaction on the outer hubs along the tangent.

  A hub is the mesh nodes of the walls within the ring's hub radius
  (:attr:`multiscale.geometry.Ring.hub_radii`) of its node, moved rigidly.
- **Outputs** per load step: the load and its displacement, each contact's force
  (sum of the penalty forces over the slave nodes of one disk-disk pair or one disk
  and one wall), the **cavity area**: the area enclosed by the walls' inner faces
  (the wall mesh's boundary loop that faces the disks, notches included), displaced,
  and VTU fields (:func:`multiscale.fem._output.write_fields`).

Lengths mm, forces N, pressures MPa.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field

import numpy as np

from multiscale._validate import (
    disk_arrays,
    finite_number,
    nonnegative_length,
    positive,
    positive_length,
)
from multiscale.errors import GeometryError, ParameterError
from multiscale.fem import meshing
from multiscale.fem.contact import DEFAULT_PENALTY, DEFAULT_TANGENTIAL_FACTOR, NodeToSegment
from multiscale.fem.experiments import FieldFrames, _frames
from multiscale.fem.materials import Material
from multiscale.fem.solver import Model, NewtonOptions, Part, Timings, solve
from multiscale.geometry import Ring

__all__ = [
    "CELL_OPTIONS",
    "CellCurve",
    "CellModel",
    "CellSetup",
    "build_cell",
    "pressure_ramp",
    "shear_ramp",
    "symmetric_disk",
    "wedged_disks",
    "write_cell",
]

log = logging.getLogger(__name__)

#: An overlap (disk-disk or disk-wall) larger than this fraction of the radius is refused:
#: a jammed DEM packing overlaps by ~1e-7 of the diameter.
MAX_OVERLAP = 1e-3


@dataclass(frozen=True)
class CellSetup:
    """One cell of ``ring`` (cell 0) with disks at ``centres_mm``, and the model's numerics.

    Parameters
    ----------
    centres_mm : (n, 2) disk centres in the ring's frame (cell 0), mm
    diameters_mm : (n,) mm
    ring : Ring
        Gives the cell, the wall thickness, the hinge, the hubs and the height h.
    particle, wall : Material
    penalty : float
        beta of :mod:`multiscale.fem.contact`.
    rotation_stiffness : float
        The disks' rotation constraint's spring, in E h (module docstring).
    contact_size_mm, grading, size_mm, wall_size_mm, hinge_size_mm : float
        The mesh (:func:`multiscale.fem.meshing.cell_with_disks`): the size at the
        contacts, their grading, the far size (inside the disks), the size in the walls
        and at the necks.
    refine_gap_mm : float
        A disk-disk or disk-wall gap below this is refined as a contact.
    reach_mm : float
        Contact search range: the most two bodies may move relative to each other.
    symmetric : bool
        Mesh the half on one side of the cell's symmetry axis and reflect it (the disks
        must be symmetric); the discrete problem is then exactly symmetric.
    friction : float
        Coulomb's mu of every contact (>= 0; default 0, frictionless): the penalty
        friction of :mod:`multiscale.fem.contact`, history carried along the ramp.
    wall_friction : float or None
        mu of the disk-wall contacts, if not ``friction``.
    tangential_factor : float
        kappa, the tangential penalty spring over the normal one.

    Raises
    ------
    ParameterError
        for no disks, a non-finite value, or a mesh or numerics parameter <= 0;
    GeometryError
        for a disk that does not fit in the cell or overlaps another (by more than
        :data:`MAX_OVERLAP` of its radius).
    """

    centres_mm: np.ndarray
    diameters_mm: np.ndarray
    ring: Ring = field(default_factory=Ring)
    particle: Material = field(default_factory=Material)
    wall: Material = field(default_factory=Material)
    penalty: float = DEFAULT_PENALTY
    rotation_stiffness: float = 1.0
    contact_size_mm: float = 0.05
    grading: float = 4.0
    size_mm: float = 2.0
    wall_size_mm: float = 0.5
    hinge_size_mm: float = 0.15
    refine_gap_mm: float = 0.5
    reach_mm: float = 2.0
    tangent_margin_mm: float = 0.0
    symmetric: bool = False
    friction: float = 0.0
    wall_friction: float | None = None
    tangential_factor: float = DEFAULT_TANGENTIAL_FACTOR

    def __post_init__(self):
        centres = np.asarray(self.centres_mm, dtype=float)
        diameters = np.asarray(self.diameters_mm, dtype=float).reshape(-1)
        if centres.size == 0 or diameters.size == 0:
            raise ParameterError("a cell FEM needs at least one disk, got none; give "
                                 "centres_mm (n, 2) and diameters_mm (n,), e.g. a DEM packing's "
                                 "positions_mm and 2 radii_mm")
        centres, diameters = disk_arrays(centres, diameters)
        object.__setattr__(self, "centres_mm", centres)
        object.__setattr__(self, "diameters_mm", diameters)
        for name in ("contact_size_mm", "size_mm", "wall_size_mm", "hinge_size_mm",
                     "refine_gap_mm", "reach_mm"):
            object.__setattr__(self, name, positive_length(name, getattr(self, name)))
        object.__setattr__(self, "tangent_margin_mm",
                           nonnegative_length("tangent_margin_mm", self.tangent_margin_mm))
        for name in ("penalty", "grading", "rotation_stiffness", "tangential_factor"):
            object.__setattr__(self, name, positive(name, getattr(self, name)))
        if self.wall_friction is None:
            object.__setattr__(self, "wall_friction", self.friction)
        for name in ("friction", "wall_friction"):
            value = finite_number(name, getattr(self, name))
            if value < 0.0:
                raise ParameterError(f"{name} must be >= 0 (Coulomb's mu), got {value!r}")
            object.__setattr__(self, name, value)
        if self.particle.plane != self.wall.plane:
            raise ParameterError("particle and wall must use the same plane idealisation, got "
                                 f"{self.particle.plane!r} and {self.wall.plane!r}")
        self._check_fit()

    def _check_fit(self) -> None:
        radii = self.radii_mm
        free = self.ring.cell.free_region
        room = np.atleast_1d(free.signed_distances(self.centres_mm)).reshape(len(radii), -1)
        room = room.min(axis=1) - radii
        largest = self.ring.cell.largest_disk_diameter
        for k in np.flatnonzero(room < -MAX_OVERLAP * radii):
            where = np.round(self.centres_mm[k], 3).tolist()
            raise GeometryError(
                f"disk {k} (diameter {2 * radii[k]:g} mm at {where} mm) does not fit in the "
                f"cell: it overlaps a wall by "
                f"{-room[k]:.4g} mm; move it inside or make it smaller (the largest disk that "
                f"fits has diameter {largest:.4f} mm)")
        distance = np.linalg.norm(self.centres_mm[:, None] - self.centres_mm[None], axis=2)
        overlap = radii[:, None] + radii[None] - distance
        np.fill_diagonal(overlap, -np.inf)
        bad = overlap > MAX_OVERLAP * np.minimum(radii[:, None], radii[None])
        if bad.any():
            j, k = (int(i) for i in np.argwhere(bad)[0])
            raise GeometryError(f"disks {j} and {k} overlap by {overlap[j, k]:.4g} mm; give "
                                "disks that do not overlap (e.g. a jammed DEM packing)")

    @property
    def radii_mm(self) -> np.ndarray:
        return self.diameters_mm / 2.0

    @property
    def thickness_mm(self) -> float:
        """The parts' height h, mm."""
        return float(self.ring.height)

    @property
    def loop(self) -> np.ndarray:
        """The cell's centre-line vertices (V, 2): inner node, the outer wall's nodes,
        inner node (counter-clockwise)."""
        return self.ring.nodes[list(self.ring.cell_nodes[0])]

    @property
    def axis(self) -> tuple[np.ndarray, np.ndarray]:
        """The cell's symmetry axis: a point and a unit direction (radial, mid-cell)."""
        angle = math.pi / self.ring.n_cells
        return np.zeros(2), np.array([math.cos(angle), math.sin(angle)])

    @property
    def tangent(self) -> np.ndarray:
        """The unit tangent of the shear, perpendicular to the axis, counter-clockwise."""
        d = self.axis[1]
        return np.array([-d[1], d[0]])

    def contact_points(self) -> np.ndarray:
        """Where two bodies are closer than ``refine_gap_mm``: disk-disk and disk-wall
        face, (n, 2) mm."""
        c, r = self.centres_mm, self.radii_mm
        points = []
        for j in range(len(r)):
            for k in range(j + 1, len(r)):
                gap = np.linalg.norm(c[k] - c[j]) - r[j] - r[k]
                if gap < self.refine_gap_mm:
                    points.append(c[j] + (c[k] - c[j]) * r[j] / (r[j] + r[k] + gap))
        loop, half = self.loop, self.ring.wall_thickness / 2.0
        for a, b in zip(loop, np.roll(loop, -1, axis=0), strict=True):
            d = (b - a) / np.linalg.norm(b - a)
            for centre, radius in zip(c, r, strict=True):
                foot = a + np.clip((centre - a) @ d, 0.0, np.linalg.norm(b - a)) * d
                distance = np.linalg.norm(centre - foot)
                if distance - half - radius < self.refine_gap_mm:
                    points.append(foot + (centre - foot) * half / distance)
        return np.array(points).reshape(-1, 2)


def symmetric_disk(ring: Ring | None = None, clearance_mm: float = 0.0) -> tuple:
    """The largest disk centred on cell 0's symmetry axis, less ``clearance_mm`` in
    diameter: ``(centre (2,), diameter)`` in mm."""
    ring = Ring() if ring is None else ring
    angle = math.pi / ring.n_cells
    direction = np.array([math.cos(angle), math.sin(angle)])
    free = ring.cell.free_region
    s = np.linspace(ring.inner_radius * 0.9, ring.outer_radius, 20001)
    room = free.signed_distances(s[:, None] * direction)
    best = int(np.argmax(room))
    return s[best] * direction, 2.0 * float(room[best]) - float(clearance_mm)


def wedged_disks(ring: Ring | None = None, inner_diameter_mm: float = 19.0,
                 outer_diameter_mm: float = 16.0) -> tuple:
    """Five disks of cell 0, mirror-symmetric about its axis, that the walls hold, and
    none touching anything on the axis: ``(centres (5, 2), diameters (5,))`` in mm, every
    contact at zero gap.

    Disks 1, 2 (``inner_diameter_mm``) sit in the inner corners, each touching the inner
    wall and its radial wall; disks 3, 4 (``outer_diameter_mm``) in the outer corners,
    each touching its radial wall and the outer wall's end chord; disk 0, on the axis,
    touches these four and no wall. Every disk's contact normals span the plane, so the
    walls hold each disk (a single disk on the axis is held by nothing along the walls
    it touches: the largest, 45.0 mm, touches the inner wall and the outer wall's middle
    chord and clears each radial wall by 0.69 mm). Mirrored disks are paired (1, 2) and
    (3, 4), and no contact lies on the axis, where a node-to-segment contact's slave node
    would face the mirrored mesh's master vertex on the axis and take the normal of one
    of its two edges. With the defaults disk 0 is 23.8 mm and every wall contact 8.6-9.7
    mm from the nodes, clear of the hinges' notches (6.3 mm).

    Raises
    ------
    GeometryError
        if the disks overlap each other or disk 0 reaches a wall.
    """
    from scipy.optimize import brentq

    ring = Ring() if ring is None else ring
    r_in = positive_length("inner_diameter_mm", inner_diameter_mm, GeometryError) / 2.0
    r_out = positive_length("outer_diameter_mm", outer_diameter_mm, GeometryError) / 2.0
    loop = ring.nodes[list(ring.cell_nodes[0])]
    half = ring.wall_thickness / 2.0

    def corner(i, r):  # the disk of radius r touching the inner faces of both walls at i
        rows, offsets = [], []
        for a, b in ((loop[i - 1], loop[i]), (loop[i], loop[(i + 1) % len(loop)])):
            e = (b - a) / np.linalg.norm(b - a)
            normal = np.array([-e[1], e[0]])  # inward: the loop is counter-clockwise
            rows.append(normal)
            offsets.append(float(normal @ a) + half + r)
        return np.linalg.solve(np.array(rows), np.array(offsets))

    inner, outer = corner(len(loop) - 1, r_in), corner(len(loop) - 2, r_out)
    angle = math.pi / ring.n_cells
    direction = np.array([math.cos(angle), math.sin(angle)])

    def misfit(s):  # disk 0 at s on the axis touching disk 1, against disk 3
        x = s * direction
        return (np.linalg.norm(x - inner) - r_in) - (np.linalg.norm(x - outer) - r_out)

    s = brentq(misfit, float(inner @ direction), float(outer @ direction), xtol=1e-13)
    centre = s * direction
    radius = float(np.linalg.norm(centre - inner)) - r_in
    mirror = 2.0 * np.outer(direction, direction) - np.eye(2)
    centres = np.array([centre, inner, mirror @ inner, outer, mirror @ outer])
    radii = np.array([radius, r_in, r_in, r_out, r_out])
    gap = np.linalg.norm(centres[:, None] - centres[None], axis=2) - radii[:, None] - radii
    touching = {(0, 1), (0, 2), (0, 3), (0, 4)}
    for j in range(5):
        for k in range(j + 1, 5):
            if (j, k) not in touching and gap[j, k] <= 0.0:
                raise GeometryError(f"disks {j} and {k} overlap by {-gap[j, k]:.4g} mm; give "
                                    "smaller corner disks")
    room = float(np.atleast_1d(ring.cell.free_region.signed_distances(centre[None]))[0])
    if radius <= 0.0 or room <= radius:
        raise GeometryError(f"the centred disk (diameter {2 * radius:.4f} mm) reaches a wall; "
                            "give larger corner disks")
    return centres, 2.0 * radii


@dataclass(frozen=True, eq=False)
class CellModel:
    """The discrete cell: its mesh and model, and what the loads and outputs need.

    Attributes
    ----------
    setup : CellSetup
    fem_mesh : FemMesh
    model : multiscale.fem.solver.Model
    contacts : list of (j, k)
        The disks of each contact of ``model.contacts``; k = -1 for the walls.
    master_walls : list of (m,) int arrays
        For a disk-wall contact, the wall (edge of the cell's loop) of each master edge.
    hubs : (V,) list of node arrays
        The wall nodes of each hub, in loop order.
    face_edges, face_normals : (f, 2) nodes and (f, 2) inward unit normals
        The loaded outer face of the outer wall.
    cavity : (c,) node indices
        The walls' inner boundary loop, in order.
    disk_dofs : (d,) int
        The dofs of the disks' nodes.
    """

    setup: CellSetup
    fem_mesh: object
    model: Model
    contacts: list
    master_walls: list
    hubs: list
    face_edges: np.ndarray
    face_normals: np.ndarray
    cavity: np.ndarray
    disk_dofs: np.ndarray

    @property
    def corner_hubs(self) -> tuple[int, int, int, int]:
        """Loop indices of the inner hubs (first, last) and the outer wall's end hubs."""
        v = len(self.hubs)
        return 0, 1, v - 2, v - 1

    @property
    def face_length_mm(self) -> float:
        p = self.model.points
        return float(np.linalg.norm(p[self.face_edges[:, 1]] - p[self.face_edges[:, 0]],
                                    axis=1).sum())

    def pressure_forces(self, pressure_mpa: float) -> np.ndarray:
        """Nodal forces (n_dofs,) of ``pressure_mpa`` on the outer face (dead load), N."""
        p, h = self.model.points, self.setup.thickness_mm
        a, b = self.face_edges[:, 0], self.face_edges[:, 1]
        length = np.linalg.norm(p[b] - p[a], axis=1)
        edge_force = (pressure_mpa * h * length)[:, None] * self.face_normals
        out = np.zeros(self.model.n_dofs)
        for nodes in (a, b):
            for c in (0, 1):
                np.add.at(out, self.model.nodal_dofs[c, nodes], 0.5 * edge_force[:, c])
        return out

    def inward_displacement(self, u: np.ndarray) -> float:
        """The outer face's mean inward displacement, mm: the area it sweeps over its
        length (the pressure's work-conjugate)."""
        p, disp = self.model.points, self.model.displacement(u)
        a, b = self.face_edges[:, 0], self.face_edges[:, 1]
        length = np.linalg.norm(p[b] - p[a], axis=1)
        mean = 0.5 * (disp[a] + disp[b])
        return float(np.sum(length * np.einsum("ij,ij->i", mean, self.face_normals))
                     / length.sum())

    def cavity_area(self, u: np.ndarray | None = None) -> float:
        """Area enclosed by the walls' inner faces (displaced by ``u``), mm^2."""
        x = self.model.points[self.cavity]
        if u is not None:
            x = x + self.model.displacement(u)[self.cavity]
        return float(0.5 * abs(np.sum(x[:, 0] * np.roll(x[:, 1], -1)
                                      - np.roll(x[:, 0], -1) * x[:, 1])))

    def contact_forces(self, states) -> dict[str, float]:
        """Each contact's force, N: ``"disk j-disk k"`` and ``"disk j-wall w"``."""
        out = {}
        n_walls = len(self.hubs)
        for (j, k), walls, state in zip(self.contacts, self.master_walls, states, strict=True):
            if k >= 0:
                out[f"disk {j}-disk {k}"] = state.total_force
                continue
            per_wall = np.bincount(walls[state.pairing], weights=state.forces,
                                   minlength=n_walls)
            for w in range(n_walls):
                out[f"disk {j}-wall {w}"] = float(per_wall[w])
        return out


def _boundary_inside(fem_mesh, name):
    """Centroid of the element next to each edge of boundary ``name`` (n, 2)."""
    mesh = fem_mesh.mesh
    elements = mesh.f2t[0, mesh.boundaries[name]]
    return mesh.p[:, mesh.t[:, elements]].mean(axis=1).T


def _segment_distance(points, a, b):
    """Distance (n,) of ``points`` to the segment a-b, and the clipped parameter (n,)."""
    d = b - a
    s = np.clip((points - a) @ d / (d @ d), 0.0, 1.0)
    return np.linalg.norm(points - (a + s[:, None] * d), axis=1), s


def _nearest_wall(points, loop) -> np.ndarray:
    """Index of the nearest centre-line segment (wall i: vertex i to i + 1) of each point."""
    distances = [_segment_distance(points, a, b)[0]
                 for a, b in zip(loop, np.roll(loop, -1, axis=0), strict=True)]
    return np.argmin(distances, axis=0)


def _loops(edges) -> list[np.ndarray]:
    """The closed loops (ordered node arrays) that ``edges`` (n, 2) form."""
    neighbours: dict[int, list[int]] = {}
    for a, b in edges:
        neighbours.setdefault(int(a), []).append(int(b))
        neighbours.setdefault(int(b), []).append(int(a))
    if any(len(v) != 2 for v in neighbours.values()):  # a recipe bug, not a user error
        raise RuntimeError("the walls' boundary is not a set of closed loops")
    seen, loops = set(), []
    for start in neighbours:
        if start in seen:
            continue
        loop, previous, node = [start], None, start
        while True:
            seen.add(node)
            nxt = [n for n in neighbours[node] if n != previous][0]
            if nxt == start:
                break
            loop.append(nxt)
            previous, node = node, nxt
        loops.append(np.array(loop))
    return loops


def _outer_face(setup, fem_mesh, points):
    """The outer face of the outer wall: edges and inward unit normals."""
    edges = fem_mesh.edges("wall_surface")
    inside = _boundary_inside(fem_mesh, "wall_surface")
    loop = setup.loop
    chain = loop[1:-1]  # the outer wall's nodes, end hub to end hub
    middle = 0.5 * (points[edges[:, 0]] + points[edges[:, 1]])
    outside = ~setup.ring.cell.centerline.contains(middle)
    best = np.full(len(middle), np.inf)
    at_end = np.zeros(len(middle), dtype=bool)
    for i in range(len(chain) - 1):
        distance, s = _segment_distance(middle, chain[i], chain[i + 1])
        nearer = distance < best
        best[nearer] = distance[nearer]
        end = ((i == 0) & (s <= 0.0)) | ((i == len(chain) - 2) & (s >= 1.0))
        at_end[nearer] = end[nearer]
    face = outside & ~at_end & (best <= setup.ring.wall_thickness / 2.0 + 1e-6)
    a, b = points[edges[face, 0]], points[edges[face, 1]]
    t = (b - a) / np.linalg.norm(b - a, axis=1)[:, None]
    normal = np.column_stack([-t[:, 1], t[:, 0]])
    sign = np.sign(np.einsum("ij,ij->i", inside[face] - 0.5 * (a + b), normal))
    return edges[face], normal * sign[:, None]


#: The rotation constraint's nodes: those within this fraction of the radius of the
#: disk's centre (away from its contacts), the centre node itself excluded.
_ROTATION_CORE = 0.5


def _rotation_rows(model, fem_mesh, setup):
    r"""One row per disk (n_disks, n_dofs): the least-squares rotation of the disk's
    nodes within :data:`_ROTATION_CORE` of its radius of its centre, times their rms
    arm, :math:`\ell(u) = \sum_i a_i^\perp\cdot u_i / (n\,\bar a)` (mm; arms
    :math:`a_i` from the nodes' centroid, so that a translation gives 0 and the
    constraint's force on the disk has no resultant, only a moment)."""
    import scipy.sparse as sp

    rows, columns, values = [], [], []
    for k, (centre, radius) in enumerate(zip(setup.centres_mm, setup.radii_mm, strict=True)):
        nodes = np.unique(model.mesh.t[:, fem_mesh.elements(f"disk_{k}")])
        arm = model.points[nodes] - centre
        distance = np.linalg.norm(arm, axis=1)
        core = (distance <= _ROTATION_CORE * radius) & (distance > 1e-9 * radius)
        if np.count_nonzero(core) < 3:  # a coarse disk: its nearest nodes
            core = np.argsort(np.where(distance > 1e-9 * radius, distance, np.inf))[:6]
        nodes = nodes[core]
        arm = model.points[nodes] - model.points[nodes].mean(axis=0)  # no net force
        rms = math.sqrt(float(np.mean(np.sum(arm ** 2, axis=1))))
        tangent = np.column_stack([-arm[:, 1], arm[:, 0]]) / (len(nodes) * rms)
        for c in (0, 1):
            rows.append(np.full(len(nodes), k))
            columns.append(model.nodal_dofs[c, nodes])
            values.append(tangent[:, c])
    return sp.csr_matrix((np.concatenate(values), (np.concatenate(rows),
                                                    np.concatenate(columns))),
                         shape=(len(setup.radii_mm), model.n_dofs))


def build_cell(setup: CellSetup, mesh_dir=None) -> CellModel:
    """Mesh the cell, and build its model with contacts, rotation constraints, hubs and faces."""
    ring = setup.ring
    mirror = setup.axis if setup.symmetric else None
    fem_mesh = meshing.cell_with_disks(
        ring.cell, setup.centres_mm, setup.diameters_mm, setup.contact_points(),
        hinge=ring.hinge, contact_size_mm=setup.contact_size_mm, grading=setup.grading,
        size_mm=setup.size_mm, wall_size_mm=setup.wall_size_mm,
        hinge_size_mm=setup.hinge_size_mm, mirror_axis=mirror, mesh_dir=mesh_dir)
    n_disks = len(setup.radii_mm)
    h = setup.thickness_mm
    parts = [Part("walls", setup.wall)] + [Part(f"disk_{k}", setup.particle)
                                           for k in range(n_disks)]
    model = Model(fem_mesh, parts, h)
    points, dofs, n = model.points, model.nodal_dofs, model.n_dofs
    e_p, e_w = setup.particle.youngs_modulus_mpa, setup.wall.youngs_modulus_mpa
    disk_nodes = np.unique(np.concatenate([model.mesh.t[:, fem_mesh.elements(f"disk_{k}")]
                                           .ravel() for k in range(n_disks)]))
    model.add_linear_penalty(_rotation_rows(model, fem_mesh, setup),
                             setup.rotation_stiffness * e_p * h)

    loop = setup.loop
    contacts, master_walls = [], []
    surfaces = [fem_mesh.edges(f"disk_{k}_surface") for k in range(n_disks)]
    inside = [_boundary_inside(fem_mesh, f"disk_{k}_surface") for k in range(n_disks)]
    c, r = setup.centres_mm, setup.radii_mm
    for j in range(n_disks):
        for k in range(j + 1, n_disks):
            if np.linalg.norm(c[k] - c[j]) - r[j] - r[k] > setup.reach_mm:
                continue
            contact = NodeToSegment.near(points, dofs, surfaces[j], surfaces[k], inside[k], e_p,
                                         h, n, setup.reach_mm, setup.penalty,
                                         setup.tangent_margin_mm, setup.friction,
                                         setup.tangential_factor)
            if contact is not None:
                model.add_contact(contact)
                contacts.append((j, k))
                master_walls.append(np.zeros(0, dtype=int))
    wall_edges = fem_mesh.edges("wall_surface")
    wall_inside = _boundary_inside(fem_mesh, "wall_surface")
    for j in range(n_disks):
        contact = NodeToSegment.near(points, dofs, surfaces[j], wall_edges, wall_inside,
                                     min(e_p, e_w), h, n, setup.reach_mm, setup.penalty,
                                     setup.tangent_margin_mm, setup.wall_friction,
                                     setup.tangential_factor)
        if contact is not None:
            model.add_contact(contact)
            contacts.append((j, -1))
            middle = 0.5 * (points[contact.master[:, 0]] + points[contact.master[:, 1]])
            master_walls.append(_nearest_wall(middle, loop))

    wall_nodes = np.unique(model.mesh.t[:, fem_mesh.elements("walls")])
    node_ids = list(ring.cell_nodes[0])
    hubs = []
    for vertex, radius in zip(loop, ring.hub_radii[node_ids], strict=True):
        near = np.linalg.norm(points[wall_nodes] - vertex, axis=1) <= radius + 1e-9
        hubs.append(wall_nodes[near])
    face_edges, face_normals = _outer_face(setup, fem_mesh, points)
    loops = _loops(wall_edges)
    cavity = [lp for lp in loops
              if setup.ring.cell.centerline.contains(points[lp]).all()]
    if len(cavity) != 1:  # a recipe bug
        raise RuntimeError(f"found {len(cavity)} inner boundary loops of the walls, not one")
    log.info("cell: %d disks, %d nodes, %d unknowns, %d contacts", n_disks,
             model.mesh.nvertices, model.n_dofs, len(contacts))
    return CellModel(setup, fem_mesh, model, contacts, master_walls, hubs, face_edges,
                     face_normals, cavity[0], model.node_dofs(disk_nodes))


@dataclass(frozen=True, eq=False)
class CellCurve:
    """The cell's response along a load path, one entry per load step.

    Attributes
    ----------
    kind : "pressure" or "shear"
    pressure_mpa, shear_mm : (n,)
        The load path: pressure on the outer face; tangential displacement of the
        outer wall's end hubs.
    inward_displacement_mm : (n,)
        The outer face's mean inward displacement.
    shear_force_n : (n,)
        Reaction on the outer wall's end hubs along the tangent.
    hub_reaction_n : (n, 2)
        Sum of the reactions on all held hubs (balances the pressure's resultant).
    cavity_area_mm2 : (n,)
    reference_area_mm2 : float
        The cavity area at rest.
    contact_forces_n : dict of (n,) arrays
        ``"disk j-disk k"``, ``"disk j-wall w"`` (w: edge w of the cell's loop).
    newton_iterations : (n,)
    n_unknowns : int
    timings : Timings
    fields : FieldFrames or None
    """

    kind: str
    pressure_mpa: np.ndarray
    shear_mm: np.ndarray
    inward_displacement_mm: np.ndarray
    shear_force_n: np.ndarray
    hub_reaction_n: np.ndarray
    cavity_area_mm2: np.ndarray
    reference_area_mm2: float
    contact_forces_n: dict
    newton_iterations: np.ndarray
    n_unknowns: int
    timings: Timings
    fields: FieldFrames | None = None

    @property
    def area_strain(self) -> np.ndarray:
        """(A0 - A) / A0 of the cavity (> 0 when it shrinks)."""
        return 1.0 - self.cavity_area_mm2 / self.reference_area_mm2

    def rows(self) -> list[dict]:
        """One dict per load step (the CSV's rows)."""
        out = []
        for i in range(len(self.pressure_mpa)):
            row = {"pressure_mpa": float(self.pressure_mpa[i]),
                   "shear_mm": float(self.shear_mm[i]),
                   "inward_displacement_mm": float(self.inward_displacement_mm[i]),
                   "shear_force_N": float(self.shear_force_n[i]),
                   "cavity_area_mm2": float(self.cavity_area_mm2[i]),
                   "area_strain": float(self.area_strain[i]),
                   "newton_iterations": int(self.newton_iterations[i])}
            row.update({f"{k} N": float(v[i]) for k, v in self.contact_forces_n.items()})
            out.append(row)
        return out


def _path(name, values, allow_negative):
    values = np.atleast_1d(np.asarray(values, dtype=object))
    out = np.array([finite_number(name, v) for v in values], dtype=float)
    if out.size == 0:
        raise ParameterError(f"{name}: give at least one load step")
    if not allow_negative and np.any(out < 0.0):
        raise ParameterError(
            f"{name} must be >= 0 MPa, got {out.tolist()}: a negative pressure would pull the "
            "outer wall outward, which neither the cord nor a hydrostatic load can do; give "
            "pressures >= 0")
    return out


def _ramp(cell: CellModel, kind, pressures, shears, options, progress, keep_fields):
    """Follow the path (pressures[i], shears[i]), i = 1..n, from rest."""
    model = cell.model
    inner = np.concatenate([cell.hubs[i] for i in (0, len(cell.hubs) - 1)])
    outer = np.concatenate([cell.hubs[i] for i in (1, len(cell.hubs) - 2)])
    fixed = np.concatenate([model.node_dofs(inner), model.node_dofs(outer)])
    n_inner = 2 * len(inner)
    tangent = cell.setup.tangent
    unit = cell.pressure_forces(1.0)
    steps = np.arange(1, len(pressures) + 1, dtype=float)
    path_p = np.concatenate([[0.0], pressures])
    path_s = np.concatenate([[0.0], shears])

    def prescribed(step):
        values = np.zeros(len(fixed))
        values[n_inner:] = np.tile(np.interp(step, np.arange(len(path_s)), path_s) * tangent,
                                   len(outer))
        return values

    def external(step):
        return np.interp(step, np.arange(len(path_p)), path_p) * unit

    timings = Timings()
    if options.damping > 0.0 or options.method == "condensed":
        results = solve(model, steps, fixed, prescribed, external, options,
                        progress=progress, timings=timings)
    else:
        first = _first_step(cell, fixed, prescribed, external, options, timings)
        results = [first] + solve(model, steps[1:], fixed, prescribed, external, options,
                                  progress=progress, timings=timings, initial=first.u,
                                  start_load=1.0)
    outer_dofs = model.nodal_dofs[:, outer]
    all_dofs = model.nodal_dofs[:, np.concatenate([inner, outer])]
    forces = [cell.contact_forces(s.contacts) for s in results]
    return CellCurve(
        kind=kind, pressure_mpa=pressures, shear_mm=shears,
        inward_displacement_mm=np.array([cell.inward_displacement(s.u) for s in results]),
        shear_force_n=np.array([float(tangent @ s.reactions[outer_dofs].sum(axis=1))
                                for s in results]),
        hub_reaction_n=np.array([s.reactions[all_dofs].sum(axis=1) for s in results]),
        cavity_area_mm2=np.array([cell.cavity_area(s.u) for s in results]),
        reference_area_mm2=cell.cavity_area(),
        contact_forces_n={k: np.array([f[k] for f in forces]) for k in forces[0]},
        newton_iterations=np.array([s.iterations for s in results]),
        n_unknowns=model.n_dofs - len(fixed), timings=timings,
        fields=_frames(model, results, steps) if keep_fields else None)


#: The cell's Newton options: the condensed contact method of
#: :func:`multiscale.fem.solver.solve` (one factorisation of the bodies per ramp;
#: ``max_iterations`` counts its outer iterations, 3-10 a step on the N7 cell). The
#: damped Newton iteration it replaced, for comparison:
#: ``NewtonOptions(damping=1e-8, max_iterations=150, max_gap_change_mm=0.5)``.
CELL_OPTIONS = NewtonOptions(method="condensed", max_iterations=40)


def _options(cell, options):
    """``options``, or the cell's default, :data:`CELL_OPTIONS` (with friction too)."""
    return CELL_OPTIONS if options is None else options


#: The penalty's scale in the stages of the first load step (continuation).
_STAGES = (1e-4, 1e-3, 1e-2, 1e-1, 1.0)


def _first_step(cell, fixed, prescribed, external, options, timings):
    """The first load step by continuation in the penalty (plain Newton only: the damped
    and the condensed iterations start from rest).

    The disks start stress-free at zero gap (a jammed packing touches to ~1e-6 mm), held
    by nothing but contacts that carry no force yet: the first Newton update sees no
    contact stiffness and pushes the outer wall by its free deflection into the disks,
    thousands of times the penetration the penalty allows, and the iterations do not
    recover. With the penalty 1e-4 of its value the same penetration is admissible;
    each stage (x10) starts from the last, with the contacts already carrying the load,
    and the last stage is the full penalty: the answer is that of the full penalty.
    """
    base = [c.stiffness.copy() for c in cell.model.contacts]
    state, start = None, 0.0
    try:
        for scale in _STAGES:
            for contact, stiffness in zip(cell.model.contacts, base, strict=True):
                contact.stiffness = stiffness * scale
            state = solve(cell.model, [1.0], fixed, prescribed, external, options,
                          timings=timings, initial=None if state is None else state.u,
                          start_load=start)[0]
            log.debug("first step, penalty x %g: %d iterations", scale, state.iterations)
            start = 1.0
    finally:
        for contact, stiffness in zip(cell.model.contacts, base, strict=True):
            contact.stiffness = stiffness
    return state


def pressure_ramp(cell: CellModel, pressures_mpa, options: NewtonOptions | None = None,
                  progress: bool = False, keep_fields: bool = True) -> CellCurve:
    """The cell under a pressure on its outer wall's outer face, the four corner hubs held.

    Parameters
    ----------
    cell : CellModel
    pressures_mpa : (n,) the pressure at each load step, >= 0 (MPa)

    Raises
    ------
    ParameterError
        for a negative or non-finite pressure.
    ConvergenceError
        if a load step does not converge (:func:`multiscale.fem.solver.solve`).
    """
    pressures = _path("pressures_mpa", pressures_mpa, allow_negative=False)
    return _ramp(cell, "pressure", pressures, np.zeros_like(pressures),
                 _options(cell, options), progress, keep_fields)


def shear_ramp(cell: CellModel, shears_mm, pressure_mpa: float = 0.0, preload_steps: int = 4,
               options: NewtonOptions | None = None, progress: bool = False,
               keep_fields: bool = True) -> CellCurve:
    """The outer wall's end hubs moved along the tangent, the inner wall's end hubs held.

    With ``pressure_mpa`` > 0 the pressure is first ramped up in ``preload_steps``
    steps (shear 0) and held while the hubs move; those steps are part of the curve.

    Raises
    ------
    ParameterError
        for a non-finite shear or a negative pressure.
    """
    shears = _path("shears_mm", shears_mm, allow_negative=True)
    pressure = float(_path("pressure_mpa", [pressure_mpa], allow_negative=False)[0])
    if pressure > 0.0:
        pre = np.linspace(pressure / preload_steps, pressure, int(preload_steps))
        pressures = np.concatenate([pre, np.full(len(shears), pressure)])
        shears = np.concatenate([np.zeros(len(pre)), shears])
    else:
        pressures = np.zeros(len(shears))
    return _ramp(cell, "shear", pressures, shears, _options(cell, options), progress,
                 keep_fields)


def write_cell(curve: CellCurve, out_dir, stem: str = "cell") -> list:
    """``<stem>.csv`` (the curve and every contact's force) and ``<stem>.pvd`` (fields)."""
    from multiscale.fem._output import write_curve

    return write_curve(curve, out_dir, stem)
