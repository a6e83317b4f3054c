r"""The whole ring with one disk per cell in the FEM, and the same ring in the DEM (issue 14).

- **Bodies**: the ring's walls as printed (the outlines of
  :meth:`multiscale.geometry.Hinge.wall_outline` with a hub at every node, the outline
  the export prints and :mod:`multiscale.fem.cell` meshes) and one disk per cell, all
  deformable, plane stress, PLA E = 3500 MPa, nu = 0.35, linear elasticity
  (:class:`~multiscale.fem.materials.Material`), as :mod:`multiscale.fem.cell`.
- **Disks**: one of ``diameter_mm`` per cell on the cell's symmetry axis, touching the
  inner wall's face (:attr:`RingSetup.disk_centre_mm`). A frictionless disk smaller than
  the cell's 45.0 mm is free until the outer wall comes down on it: the DEM's disk (at
  the inscribed circle's centre) is then pushed onto the inner wall without resistance,
  the state this placement starts from. Each disk is held against its two zero-energy
  motions by linear constraints: its rotation (``cell._rotation_rows``) and its slide
  across the axis (the mean tangential displacement of its core nodes), each a spring
  ``rotation_stiffness`` E h. In the symmetric state neither does work.
- **Contacts**: frictionless penalty contact disk-wall, node to segment, disk slave,
  within ``reach_mm`` (:class:`multiscale.fem.contact.NodeToSegment`), as the cell.
- **Load**: the DEM's bulk loads: a dead pressure P on the outer face of the outer walls
  (hubs and notches included; the DEM's hydrostatic load acts on the outer wall's
  centre-line, 1 mm inside that face), or a cord round the convex hull of the outer face
  (:meth:`RingFem.nodal_cord_forces`: it touches only the hubs' outermost faces, as the
  DEM's touches only the outer nodes), of tension T = P R h for the equivalent pressure
  P (the DEM's ``P = T f/(R h)`` with f = 1).
- **Symmetry**: ``full=False`` (the default) solves the ring's fundamental domain: one
  sector (cell 0 between its radial walls' centre-lines,
  :func:`multiscale.fem.meshing.ring_sector`, a mirrored mesh) whose displacements are
  u = T v in the unknowns v of its half between the ray at 0 and the cell's axis: the
  other half is the mirror image (u_j = M u_i for each mirror pair of nodes), a node on
  the axis moves along it, and a node of the cut at 0 along the ray (which with the
  mirror makes u(B) = R(2 pi/n) u(A) on the cut at 2 pi/n: the cyclic condition).
  Exact for the designed (16-fold and mirror symmetric) ring under the symmetric load
  while the ring keeps that symmetry (no wall buckled); no rigid motion is left, and
  the sector's soft chiral twist (the inner wall turning against the outer, held by the
  necks only, which the squeezed disks soften through contact terms that the
  node-to-segment tangent leaves out: Newton's method converged linearly there) is
  excluded. ``full=True`` tiles the 16 sectors
  (:func:`multiscale.fem.meshing.ring_with_disks`) and holds the ring by three dofs on
  its mirror lines: u_y at 0 deg, u_x at 90 deg, u_y at 180 deg (the innermost nodes
  there), which remove its translations and rotation and carry no load.
- **Outputs** per load step (:class:`RingCurve`): the cavity area (inside the ring's
  inner boundary, hubs and notches included; the DEM's is inside the inner wall's
  centre-line: both shrink by the same strain to within the walls' bending), the area
  strain, B(P) = dP/d(strain) by the DEM's local slope
  (:func:`multiscale.measure.moduli.bulk_modulus`) and the secant P/strain, every
  disk-wall contact force, the reactions of the rigid-body constraints, the pressure's
  resultant, and VTU/PVD fields (:func:`write_ring`).

:func:`dem_ring_ramp` runs the ring DEM (:meth:`multiscale.ring.model.RingModel.build`:
the designed ring, no imperfection, no clearance, FEM-calibrated stiffness, one disk per
cell at the FEM's place, frictionless) along the same pressures, and
:func:`compare_ring` returns both curves with the check of the issue: B within 10 %
where no wall has buckled. :func:`hand_estimate` is the empty ring as a frame of
pin-jointed bars with the printed necks' axial compliance.

Lengths mm, forces N, pressures MPa.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
from scipy.spatial import ConvexHull

from multiscale._validate import nonnegative_length, positive, positive_length
from multiscale.errors import GeometryError, ParameterError
from multiscale.fem import meshing
from multiscale.fem.cell import _boundary_inside, _nearest_wall, _rotation_rows
from multiscale.fem.contact import DEFAULT_PENALTY, NodeToSegment
from multiscale.fem.experiments import FieldFrames, _frames
from multiscale.fem.materials import Material
from multiscale.fem.solver import Model, NewtonOptions, Part, Timings, solve
from multiscale.geometry import Ring

__all__ = ["RING_OPTIONS", "WALL_NAMES", "DemRingCurve", "RingComparison", "RingCurve", "RingFem",
           "RingSetup", "build_ring", "compare_ring", "dem_ring_ramp", "hand_estimate",
           "hub_buckling_pressure", "ring_pressure_ramp", "write_ring"]

log = logging.getLogger(__name__)

#: The walls of a cell's loop (edge i from loop node i to i + 1), as in
#: :attr:`multiscale.geometry.Ring.cell_bonds`.
WALL_NAMES = ("radial", "outer 0", "outer 1", "outer 2", "radial next", "inner")
#: The ring's Newton options: the damped (Levenberg-Marquardt) iteration of
#: :func:`multiscale.fem.solver.solve` on the total potential energy (the cell's options
#: before the condensed method), which needs of the model only its internal forces,
#: contact states and energy, and so works on the sector's reduction: 3 factorisations a
#: step. (The condensed method reads the model's stiffness and dofs node by node, which
#: the reduction's unknowns are not.)
RING_OPTIONS = NewtonOptions(damping=1e-8, max_iterations=150, max_gap_change_mm=0.5)
#: The disks' core, for the slide constraint: nodes within this fraction of the radius.
_CORE = 0.5


def _rotation(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s], [s, c]])


@dataclass(frozen=True)
class RingSetup:
    """The ring, its disks (one per cell, or none) and the model's numerics.

    Parameters
    ----------
    diameter_mm : float
        The disks' diameter (0: the empty ring).
    ring : Ring
        The designed ring (16-fold and mirror symmetric; default joints).
    particle, wall : Material
    full : bool
        Mesh and solve the whole ring (True) or one sector with the cyclic condition.
    penalty, rotation_stiffness : float
        As :class:`multiscale.fem.cell.CellSetup` (rotation and slide springs in E h).
    contact_size_mm, grading, size_mm, wall_size_mm, hinge_size_mm : float
        The mesh (:func:`multiscale.fem.meshing.ring_sector`).
    refine_gap_mm : float
        A disk-wall gap below this at rest is refined as a contact (the disk's gap to
        the outer wall closes under load: refine it).
    reach_mm : float
        Contact search range.
    large_rotations : bool
        Walls and disks geometrically nonlinear (the compressible neo-Hookean law of
        :func:`multiscale.fem.elasticity.neo_hookean`, whose small-strain limit is the
        linear law): the ring's stability under the cord (its hubs turning) is then in
        the FEM, solved by plain Newton. Default: linear elasticity.
    anchor_n_per_mm : float
        A spring (N/mm) on each disk's radial displacement (the mean of its core nodes'
        along the cell's axis): it holds a disk that no wall holds yet (44 and 44.5 mm
        disks until the outer wall comes down on them; the penalty contact at zero gap
        flips between open and closed and the iteration does not settle). Its force,
        below 1e-2 N mm^-1 x the disk's travel (< 1e-2 N), is left out of the contacts.
    """

    diameter_mm: float = 0.0
    ring: Ring = field(default_factory=Ring)
    particle: Material = field(default_factory=Material)
    wall: Material = field(default_factory=Material)
    full: bool = False
    penalty: float = DEFAULT_PENALTY
    rotation_stiffness: float = 1.0
    contact_size_mm: float = 0.1
    grading: float = 4.0
    size_mm: float = 2.0
    wall_size_mm: float = 1.0
    hinge_size_mm: float = 0.25
    refine_gap_mm: float = 1.5
    reach_mm: float = 3.0
    anchor_n_per_mm: float = 1e-2
    large_rotations: bool = False

    def __post_init__(self):
        object.__setattr__(self, "diameter_mm",
                           nonnegative_length("diameter_mm", self.diameter_mm))
        for name in ("contact_size_mm", "size_mm", "wall_size_mm", "hinge_size_mm",
                     "refine_gap_mm", "reach_mm"):
            object.__setattr__(self, name, positive_length(name, getattr(self, name)))
        for name in ("penalty", "grading", "rotation_stiffness", "anchor_n_per_mm"):
            object.__setattr__(self, name, positive(name, getattr(self, name)))
        if self.particle.plane != self.wall.plane:
            raise ParameterError("particle and wall must use the same plane idealisation, got "
                                 f"{self.particle.plane!r} and {self.wall.plane!r}")
        if self.ring.joint_spacing is not None or self.ring.joint_offset != 0.0:
            raise ParameterError("the ring FEM meshes the designed ring (default joints), whose "
                                 "cells are mirror symmetric; give a ring without joint_spacing "
                                 "or joint_offset")
        if self.diameter_mm > 0.0:
            room = float(np.min(self.ring.cell.free_region.signed_distances(
                self.disk_centre_mm)))
            largest = self.ring.largest_disk_diameter
            if room < self.diameter_mm / 2.0 - 1e-6:
                raise GeometryError(
                    f"a {self.diameter_mm:g} mm disk on the inner wall overlaps the cell's walls "
                    f"by {self.diameter_mm / 2.0 - room:.4g} mm; the largest that fits has "
                    f"diameter {largest:.4f} mm")

    @property
    def thickness_mm(self) -> float:
        return float(self.ring.height)

    @property
    def axis(self) -> np.ndarray:
        """Cell 0's symmetry axis, a unit vector (angle pi / n)."""
        a = math.pi / self.ring.n_cells
        return np.array([math.cos(a), math.sin(a)])

    @property
    def disk_centre_mm(self) -> np.ndarray:
        """Cell 0's disk: on the axis, touching the inner wall's face, (2,) mm."""
        a = math.pi / self.ring.n_cells
        s = self.ring.inner_radius * math.cos(a) + self.ring.wall_thickness / 2.0
        return (s + self.diameter_mm / 2.0) * self.axis

    @property
    def n_disks(self) -> int:
        """Disks in the model: one per cell of the mesh (0 for the empty ring)."""
        if self.diameter_mm == 0.0:
            return 0
        return self.ring.n_cells if self.full else 1

    def contact_points(self) -> np.ndarray:
        """Where cell 0's disk comes within ``refine_gap_mm`` of a wall's face, (n, 2)."""
        if self.diameter_mm == 0.0:
            return np.zeros((0, 2))
        c, r = self.disk_centre_mm, self.diameter_mm / 2.0
        loop = self.ring.nodes[list(self.ring.cell_nodes[0])]
        half, points = self.ring.wall_thickness / 2.0, []
        for a, b in zip(loop, np.roll(loop, -1, axis=0), strict=True):
            d = (b - a) / np.linalg.norm(b - a)
            foot = a + np.clip((c - a) @ d, 0.0, np.linalg.norm(b - a)) * d
            distance = np.linalg.norm(c - foot)
            if distance - half - r < self.refine_gap_mm:
                points.append(foot + (c - foot) * half / distance)
        return np.array(points).reshape(-1, 2)


@dataclass(frozen=True, eq=False)
class RingFem:
    """The discrete ring: mesh, model, contacts, constraints and what the outputs need.

    Attributes
    ----------
    setup : RingSetup
    fem_mesh : FemMesh
    model : Model, or for the sector its reduction to the fundamental domain (u = T v;
        ``model.full`` the sector's Model, ``model.expand(v)`` its u)
    contacts : list of (cell, wall index (m,) of each master edge)
        One per disk, in the order of ``model.contacts``.
    fixed : (k,) int
        The rigid-body constraints' dofs.
    face_edges, face_normals : the loaded outer face: (f, 2) nodes, (f, 2) inward normals
    cavity : (c,) nodes of the ring's inner boundary, in order (the sector: a chain from
        the cut at 0 to the cut at 2 pi/n; the full ring: a closed loop)
    """

    setup: RingSetup
    fem_mesh: object
    model: Model
    contacts: list
    fixed: np.ndarray
    face_edges: np.ndarray
    face_normals: np.ndarray
    cavity: np.ndarray

    @property
    def sectors(self) -> int:
        """Sectors the model stands for (n for the cyclic model, whose values are one
        sector's: areas and resultants are multiplied by it)."""
        return 1 if self.setup.full else self.setup.ring.n_cells

    @property
    def n_unknowns(self) -> int:
        return self.model.n_dofs - len(self.fixed)

    @property
    def sector_model(self) -> Model:
        """The :class:`Model` of the mesh (for the sector, the one the reduction wraps)."""
        return self.model.full if isinstance(self.model, _Reduced) else self.model

    def nodal_pressure_forces(self, pressure_mpa: float) -> np.ndarray:
        """Forces (n_nodes, 2) of ``pressure_mpa`` on the outer face (dead load), N."""
        p, h = self.model.points, self.setup.thickness_mm
        a, b = self.face_edges[:, 0], self.face_edges[:, 1]
        length = np.linalg.norm(p[b] - p[a], axis=1)
        edge_force = (pressure_mpa * h * length)[:, None] * self.face_normals
        out = np.zeros((len(p), 2))
        for nodes in (a, b):
            np.add.at(out, nodes, 0.5 * edge_force)
        return out

    def pressure_forces(self, pressure_mpa: float) -> np.ndarray:
        """The same as the model's load vector (n_dofs,) (the sector's: T^T f), N."""
        return self._load_vector(self.nodal_pressure_forces(pressure_mpa))

    def _load_vector(self, nodal: np.ndarray) -> np.ndarray:
        full = self.sector_model
        f = np.zeros(full.n_dofs)
        f[full.nodal_dofs.T] = nodal
        return self.model.transform.T @ f if isinstance(self.model, _Reduced) else f

    def nodal_cord_forces(self, tension_n: float) -> np.ndarray:
        r"""Forces (n_nodes, 2) of a cord of tension ``tension_n`` round the ring (dead
        load), N.

        The cord is taut round the convex hull of the outer face, the hub faces the
        outermost points: at each hull vertex :math:`x_k` it pulls towards both its
        neighbours, :math:`F_k = T(\hat e_{k-1} + \hat e_{k+1})` (minus the gradient of
        T times the hull's perimeter, as the DEM's cord), and nowhere else. Where the
        cord wraps a rounded hub over several mesh nodes this is the pressure
        :math:`T/\rho` of a cord on a curve of radius :math:`\rho`. The sector's hull
        is that of its outer face and its two neighbours' (rotated copies); a vertex on
        a cut (the radial walls' centre-lines, where the outer hubs are halved) is
        shared with the neighbour, and gets half its force.
        """
        tension = float(tension_n)
        p = self.model.points
        outer = np.unique(self.face_edges)
        n = self.setup.ring.n_cells
        copies = [0.0] if self.setup.full else [-2.0 * math.pi / n, 0.0, 2.0 * math.pi / n]
        cloud = np.vstack([p[outer] @ _rotation(a).T for a in copies])
        own = np.zeros(len(cloud), dtype=bool)
        own[len(outer) * copies.index(0.0): len(outer) * (copies.index(0.0) + 1)] = True
        # the cut nodes appear twice (a node and its neighbour's image): one hull vertex
        _, first, index = np.unique(np.round(cloud, 9), axis=0, return_index=True,
                                    return_inverse=True)
        hull = ConvexHull(cloud[first]).vertices  # counter-clockwise
        x = cloud[first][hull]
        to_prev = np.roll(x, 1, axis=0) - x
        to_next = np.roll(x, -1, axis=0) - x
        force = tension * (to_prev / np.linalg.norm(to_prev, axis=1)[:, None]
                           + to_next / np.linalg.norm(to_next, axis=1)[:, None])
        at = np.full(len(first), -1)
        at[hull] = np.arange(len(hull))
        out = np.zeros((len(p), 2))
        if not self.setup.full:
            ray = np.array([math.cos(2.0 * math.pi / n), math.sin(2.0 * math.pi / n)])
            cut = (np.abs(p[outer, 1]) < 1e-6) | (
                np.abs(ray[0] * p[outer, 1] - ray[1] * p[outer, 0]) < 1e-6)
        else:
            cut = np.zeros(len(outer), dtype=bool)
        for k, node in enumerate(outer):
            row = len(outer) * copies.index(0.0) + k
            vertex = at[index[row]]
            if own[row] and vertex >= 0:
                out[node] = force[vertex] * (0.5 if cut[k] else 1.0)
        return out

    def cord_forces(self, tension_n: float) -> np.ndarray:
        """:meth:`nodal_cord_forces` as the model's load vector (n_dofs,), N."""
        return self._load_vector(self.nodal_cord_forces(tension_n))

    def cord_tension_n(self, pressure_mpa: float) -> float:
        """The tension whose equivalent pressure is ``pressure_mpa``: T = P R h, R the
        ring's outer radius (the DEM's :math:`P = T f/(R h)` with f = 1, the cord on
        every outer wall), N."""
        ring = self.setup.ring
        return float(pressure_mpa) * float(ring.outer_radius) * float(ring.height)

    def cavity_area(self, u: np.ndarray | None = None) -> float:
        """Area inside the ring's inner boundary (displaced by ``u``), mm^2: the polygon of
        the boundary's nodes (the sector: n times the fan from the origin over its chain,
        exact under the cyclic condition)."""
        x = self.model.points[self.cavity]
        if u is not None:
            x = x + self.model.displacement(u)[self.cavity]
        if self.setup.full:
            nxt = np.roll(x, -1, axis=0)
        else:
            x, nxt = x[:-1], x[1:]
        return float(abs(0.5 * np.sum(x[:, 0] * nxt[:, 1] - nxt[:, 0] * x[:, 1]))
                     * self.sectors)

    def contact_forces(self, states) -> dict[str, float]:
        """Each disk-wall contact's force, N: ``"cell c-<wall>"`` (:data:`WALL_NAMES`)."""
        out = {}
        for (cell, walls), state in zip(self.contacts, states, strict=True):
            per_wall = np.bincount(walls[state.pairing], weights=state.forces,
                                   minlength=len(WALL_NAMES))
            for w, name in enumerate(WALL_NAMES):
                out[f"cell {cell}-{name}"] = float(per_wall[w])
        return out

    def symmetry_error(self, u: np.ndarray) -> float:
        """The full ring's departure from 16-fold symmetry: the largest difference between
        a cell's displacements rotated back onto cell 0 and cell 0's, over the largest
        displacement (0 for the cyclic model, symmetric by construction)."""
        if not self.setup.full:
            return 0.0
        n = self.setup.ring.n_cells
        disp = self.model.displacement(u).reshape(n, -1, 2)
        back = np.stack([disp[c] @ _rotation(-2.0 * math.pi * c / n).T for c in range(n)])
        scale = float(np.max(np.linalg.norm(disp, axis=2)))
        return float(np.max(np.linalg.norm(back - back[0], axis=2)) / max(scale, 1e-300))


def _chains(edges) -> list[np.ndarray]:
    """The loops and the open chains (ordered node arrays) that ``edges`` form."""
    neighbours: dict[int, list[int]] = {}
    for a, b in edges:
        neighbours.setdefault(int(a), []).append(int(b))
        neighbours.setdefault(int(b), []).append(int(a))
    if any(len(v) > 2 for v in neighbours.values()):  # a recipe bug
        raise RuntimeError("the walls' boundary branches")
    seen, out = set(), []
    starts = [n for n, v in neighbours.items() if len(v) == 1] + list(neighbours)
    for start in starts:
        if start in seen:
            continue
        chain, previous, node = [start], None, start
        seen.add(start)
        while True:
            nxt = [n for n in neighbours[node] if n != previous]
            if not nxt or nxt[0] == start:
                break
            previous, node = node, nxt[0]
            seen.add(node)
            chain.append(node)
        out.append(np.array(chain))
    return out


def _innermost_on_ray(points, angle) -> int:
    d = np.array([math.cos(angle), math.sin(angle)])
    on = np.flatnonzero((np.abs(d[0] * points[:, 1] - d[1] * points[:, 0]) < 1e-6)
                        & (points @ d > 0.0))
    return int(on[np.argmin(points[on] @ d)])


def _slide_rows(model, fem_mesh, centres, radii, axes):
    """One row per disk: the mean displacement of its core nodes across its cell's axis."""
    rows, columns, values = [], [], []
    for k, (centre, radius, axis) in enumerate(zip(centres, radii, axes, strict=True)):
        nodes = np.unique(model.mesh.t[:, fem_mesh.elements(f"disk_{k}")])
        nodes = nodes[np.linalg.norm(model.points[nodes] - centre, axis=1) <= _CORE * radius]
        across = np.array([-axis[1], axis[0]])
        for c in (0, 1):
            rows.append(np.full(len(nodes), k))
            columns.append(model.nodal_dofs[c, nodes])
            values.append(np.full(len(nodes), across[c] / len(nodes)))
    return sp.csr_matrix((np.concatenate(values), (np.concatenate(rows),
                                                    np.concatenate(columns))),
                         shape=(len(radii), model.n_dofs))


def _fundamental_transform(points, axis) -> sp.csr_matrix:
    """T (2 n_nodes, n_v): the sector's displacements from those of its half below the
    axis (module docstring)."""
    from scipy.spatial import cKDTree

    from multiscale.fem._mirror import mirror_matrix, reflect

    distance, partner = cKDTree(points).query(reflect(points, np.zeros(2), axis), k=1)
    if np.any(distance > 1e-6):  # a recipe bug: the sector's mesh is mirrored
        raise RuntimeError("the sector's mesh is not mirror symmetric")
    side = axis[0] * points[:, 1] - axis[1] * points[:, 0]  # < 0 below the axis
    on_axis = np.abs(side) < 1e-6
    on_ray = (np.abs(points[:, 1]) < 1e-6) & ~on_axis
    blocks, columns, count = {}, {}, 0
    for node in np.flatnonzero((side < 0.0) | on_axis):
        if on_axis[node] or on_ray[node]:
            blocks[node] = (axis if on_axis[node] else np.array([1.0, 0.0]))[:, None]
            columns[node] = [count]
            count += 1
        else:
            blocks[node], columns[node] = np.eye(2), [count, count + 1]
            count += 2
    mirror = mirror_matrix(axis)
    for node in np.flatnonzero((side > 0.0) & ~on_axis):
        blocks[node], columns[node] = mirror @ blocks[partner[node]], columns[partner[node]]
    rows, cols, values = [], [], []
    for node, block in blocks.items():
        for c in (0, 1):
            rows += [2 * node + c] * len(columns[node])
            cols += columns[node]
            values += list(block[c])
    return sp.csr_matrix((values, (rows, cols)), shape=(2 * len(points), count))


class _Reduced:
    """A :class:`Model` in the unknowns v of u = T v: what :func:`solve` and the outputs
    call (internal forces, contact states, energy), T-transformed. The reduction is
    exact at finite rotations too (the mirror and the cyclic condition are linear in u
    for a symmetric deformation), so a geometrically nonlinear model reduces alike.

    Requires the model's dofs to be ordered node by node (x, y), as skfem's vector P1
    basis numbers them.
    """

    def __init__(self, model: Model, transform: sp.csr_matrix):
        if not np.array_equal(model.nodal_dofs.T.ravel(), np.arange(model.n_dofs)):
            raise RuntimeError("the reduction needs the dofs node by node")  # skfem changed
        self.full, self.transform = model, transform
        self.n_dofs = transform.shape[1]
        self.nonlinear = model.nonlinear
        self._stiffness = None
        if not self.nonlinear:
            stiffness = model.internal(np.zeros(model.n_dofs))[1]
            self._stiffness = (transform.T @ stiffness @ transform).tocsr()
        self.mesh, self.contacts = model.mesh, model.contacts

    @property
    def points(self) -> np.ndarray:
        return self.full.points

    def expand(self, v: np.ndarray) -> np.ndarray:
        return self.transform @ v

    def displacement(self, v: np.ndarray) -> np.ndarray:
        return self.full.displacement(self.expand(v))

    def internal(self, v: np.ndarray):
        if self._stiffness is not None:
            return self._stiffness @ v, self._stiffness
        force, stiffness = self.full.internal(self.expand(v))
        return self.transform.T @ force, (self.transform.T @ stiffness @ self.transform).tocsr()

    def contact_states(self, v: np.ndarray, pairings=None) -> list:
        from dataclasses import replace

        return [replace(s, jacobian=(s.jacobian @ self.transform).tocsr())
                for s in self.full.contact_states(self.expand(v), pairings)]

    def pairings_hold(self, v: np.ndarray, pairings) -> bool:
        return self.full.pairings_hold(self.expand(v), pairings)

    @property
    def frictional(self) -> bool:
        return self.full.frictional

    def commit(self, states, v: np.ndarray) -> None:
        self.full.commit(states, self.expand(v))

    def energy(self, v: np.ndarray, states, external: np.ndarray) -> float:
        if self._stiffness is None:
            raise ParameterError("the energy is written for linear parts only: solve the "
                                 "large-rotation ring with plain Newton (NewtonOptions())")
        contact = sum(0.5 * float(s.stiffness @ s.penetration ** 2) for s in states)
        return 0.5 * float(v @ (self._stiffness @ v)) + contact - float(external @ v)

    def von_mises(self, v: np.ndarray) -> np.ndarray:
        return self.full.von_mises(self.expand(v))


def build_ring(setup: RingSetup, mesh_dir=None) -> RingFem:
    """Mesh the ring (a sector or all of it) and build its model."""
    ring, h = setup.ring, setup.thickness_mm
    n = ring.n_cells
    angle = 2.0 * math.pi / n
    centres = [setup.disk_centre_mm] if setup.diameter_mm > 0.0 else []
    diameters = [setup.diameter_mm] if setup.diameter_mm > 0.0 else []
    recipe = meshing.ring_with_disks if setup.full else meshing.ring_sector
    fem_mesh = recipe(ring, centres, diameters, setup.contact_points(),
                      contact_size_mm=setup.contact_size_mm, grading=setup.grading,
                      size_mm=setup.size_mm, wall_size_mm=setup.wall_size_mm,
                      hinge_size_mm=setup.hinge_size_mm, mesh_dir=mesh_dir)
    n_disks = setup.n_disks
    law = "neo-hookean" if setup.large_rotations else "linear"
    parts = [Part("walls", setup.wall, law)] + [Part(f"disk_{k}", setup.particle, law)
                                                for k in range(n_disks)]
    model = Model(fem_mesh, parts, h)
    points = model.points
    e_p, e_w = setup.particle.youngs_modulus_mpa, setup.wall.youngs_modulus_mpa
    cells = np.arange(n_disks)
    disk_centres = np.array([setup.disk_centre_mm @ _rotation(c * angle).T for c in cells]
                            ).reshape(-1, 2)
    axes = np.array([setup.axis @ _rotation(c * angle).T for c in cells]).reshape(-1, 2)
    if n_disks:
        disks = _Disks(disk_centres, np.full(n_disks, setup.diameter_mm / 2.0))
        model.add_linear_penalty(_rotation_rows(model, fem_mesh, disks),
                                 setup.rotation_stiffness * e_p * h)
        model.add_linear_penalty(_slide_rows(model, fem_mesh, disk_centres, disks.radii_mm,
                                             axes), setup.rotation_stiffness * e_p * h)
        radial = np.column_stack([axes[:, 1], -axes[:, 0]])  # _slide_rows takes the normal
        model.add_linear_penalty(_slide_rows(model, fem_mesh, disk_centres, disks.radii_mm,
                                             radial), setup.anchor_n_per_mm)

    wall_edges = fem_mesh.edges("wall_surface")
    wall_inside = _boundary_inside(fem_mesh, "wall_surface")
    contacts = []
    for k in range(n_disks):
        contact = NodeToSegment.near(points, model.nodal_dofs, fem_mesh.edges(f"disk_{k}_surface"),
                                     wall_edges, wall_inside, min(e_p, e_w), h, model.n_dofs,
                                     setup.reach_mm, setup.penalty)
        if contact is None:  # a recipe bug: the disk touches the inner wall
            raise RuntimeError(f"disk {k} has no wall within reach")
        model.add_contact(contact)
        loop = ring.nodes[list(ring.cell_nodes[k])]
        middle = 0.5 * (points[contact.master[:, 0]] + points[contact.master[:, 1]])
        contacts.append((k, _nearest_wall(middle, loop)))

    chains = _chains(wall_edges)
    closed = [len(c) > 2 and _is_loop(c, wall_edges) for c in chains]
    boundary = [c for c, loop in zip(chains, closed, strict=True) if loop == setup.full]
    if len(boundary) < 2:  # a recipe bug
        raise RuntimeError(f"found {len(boundary)} inner/outer boundaries of the walls, not 2")
    radius = [float(np.mean(np.linalg.norm(points[c], axis=1))) for c in boundary]
    cavity, outer = boundary[int(np.argmin(radius))], boundary[int(np.argmax(radius))]
    if not setup.full and points[cavity[0], 1] > points[cavity[-1], 1]:
        cavity = cavity[::-1]  # from the cut at 0 to the cut at 2 pi / n
    face_edges, face_normals = _face(fem_mesh, outer, wall_edges, wall_inside)
    if setup.full:
        fixed = np.array([model.nodal_dofs[1, _innermost_on_ray(points, 0.0)],
                          model.nodal_dofs[0, _innermost_on_ray(points, 0.5 * math.pi)],
                          model.nodal_dofs[1, _innermost_on_ray(points, math.pi)]])
        solved = model
    else:  # the fundamental domain leaves no rigid motion
        fixed = np.zeros(0, dtype=int)
        solved = _Reduced(model, _fundamental_transform(points, setup.axis))
    log.info("ring (%s): %d disks, %d nodes, %d unknowns", "full" if setup.full else
             "one sector, cyclic", n_disks, model.mesh.nvertices, solved.n_dofs - len(fixed))
    return RingFem(setup, fem_mesh, solved, contacts, fixed, face_edges, face_normals, cavity)


@dataclass(frozen=True)
class _Disks:
    """What :func:`multiscale.fem.cell._rotation_rows` reads of a setup."""

    centres_mm: np.ndarray
    radii_mm: np.ndarray


def _is_loop(chain, edges) -> bool:
    ends = {tuple(sorted((int(a), int(b)))) for a, b in edges}
    return tuple(sorted((int(chain[0]), int(chain[-1])))) in ends


def _face(fem_mesh, outer, wall_edges, wall_inside):
    """The edges of the outer boundary ``outer`` (node chain) and their inward normals."""
    on = np.zeros(fem_mesh.mesh.nvertices, dtype=bool)
    on[outer] = True
    face = on[wall_edges[:, 0]] & on[wall_edges[:, 1]]
    edges = wall_edges[face]
    p = fem_mesh.points
    a, b = p[edges[:, 0]], p[edges[:, 1]]
    t = (b - a) / np.linalg.norm(b - a, axis=1)[:, None]
    normal = np.column_stack([-t[:, 1], t[:, 0]])
    sign = np.sign(np.einsum("ij,ij->i", wall_inside[face] - 0.5 * (a + b), normal))
    return edges, normal * sign[:, None]


# ----------------------------------------------------------------- the ramp
class _CavityCurve:
    """What the FEM's and the DEM's ring curves compute alike from their ``pressure_mpa``,
    ``cavity_area_mm2``, ``reference_area_mm2`` and ``contact_forces_n``."""

    @property
    def area_strain(self) -> np.ndarray:
        """(A0 - A) / A0 of the cavity (> 0 when it shrinks)."""
        return 1.0 - self.cavity_area_mm2 / self.reference_area_mm2

    def bulk_modulus(self) -> np.ndarray:
        """B = dP/d(strain) at every step, MPa (the DEM's local slope)."""
        return _local_b(self.pressure_mpa, self.area_strain)

    def disk_wall_total_n(self) -> np.ndarray:
        """Sum of every disk-wall contact force, per step (n,), N."""
        if not self.contact_forces_n:
            return np.zeros(len(self.pressure_mpa))
        return np.sum(list(self.contact_forces_n.values()), axis=0)


@dataclass(frozen=True, eq=False)
class RingCurve(_CavityCurve):
    """The ring's response along a pressure ramp; one entry per load step, the first at
    rest (P = 0).

    Attributes
    ----------
    pressure_mpa : (n,)
    cavity_area_mm2 : (n,)
        Inside the ring's inner boundary (the whole ring's, also for the cyclic model).
    reference_area_mm2 : float
    contact_forces_n : dict of (n,) arrays, ``"cell c-<wall>"``
    reaction_n : (n, k)
        The rigid-body constraints' reactions (should vanish).
    resultant_n : (n, 2)
        The load's resultant on the model (the whole ring: 0).
    symmetry_error : (n,)
        :meth:`RingFem.symmetry_error`.
    newton_iterations : (n,) (factorisations with the damped iteration)
    n_unknowns : int
    timings : Timings
    fields : FieldFrames or None
    """

    pressure_mpa: np.ndarray
    cavity_area_mm2: np.ndarray
    reference_area_mm2: float
    contact_forces_n: dict
    reaction_n: np.ndarray
    resultant_n: np.ndarray
    symmetry_error: np.ndarray
    newton_iterations: np.ndarray
    n_unknowns: int
    timings: Timings
    fields: FieldFrames | None = None

    def secant_modulus(self) -> np.ndarray:
        """P / strain at every step (nan at rest), MPa."""
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(self.area_strain != 0.0, self.pressure_mpa / self.area_strain,
                            np.nan)

    def rows(self) -> list[dict]:
        b, secant = self.bulk_modulus(), self.secant_modulus()
        out = []
        for i in range(len(self.pressure_mpa)):
            row = {"pressure_mpa": float(self.pressure_mpa[i]),
                   "cavity_area_mm2": float(self.cavity_area_mm2[i]),
                   "area_strain": float(self.area_strain[i]),
                   "bulk_modulus_mpa": float(b[i]), "secant_modulus_mpa": float(secant[i]),
                   "max_reaction_N": float(np.max(np.abs(self.reaction_n[i]), initial=0.0)),
                   "symmetry_error": float(self.symmetry_error[i]),
                   "newton_iterations": int(self.newton_iterations[i])}
            row.update({f"{k} N": float(v[i]) for k, v in self.contact_forces_n.items()})
            out.append(row)
        return out


def _local_b(pressure, strain) -> np.ndarray:
    from multiscale.measure.moduli import bulk_modulus

    n = len(pressure)
    if n < 2:
        return np.full(n, np.nan)
    window = min(5, n)
    return bulk_modulus(pressure, strain, window=window, degree=min(2, window - 1)).modulus


def _pressures(values) -> np.ndarray:
    p = np.atleast_1d(np.asarray(values, dtype=float))
    if p.size == 0 or not np.all(np.isfinite(p)) or np.any(p <= 0.0) or np.any(np.diff(p) <= 0):
        raise ParameterError(f"pressures_mpa must be > 0 MPa and increasing, got {p.tolist()}; "
                             "give the loaded steps (the ramp starts at rest)")
    return p


def ring_pressure_ramp(fem: RingFem, pressures_mpa, options: NewtonOptions | None = None,
                       progress: bool = False, keep_fields: bool = True,
                       load: str = "pressure") -> RingCurve:
    """The ring under a pressure on its outer face, from rest through ``pressures_mpa``.

    ``load``: ``"pressure"`` (a dead pressure on the outer face) or ``"cord"`` (a cord
    round the hull of the outer face, :meth:`RingFem.nodal_cord_forces`, of the tension
    whose equivalent pressure is each of ``pressures_mpa``: T = P R h,
    :meth:`RingFem.cord_tension_n`). ``options``: default :data:`RING_OPTIONS` (the
    damped iteration) with disks, plain Newton for the empty ring (a linear problem) and
    for large rotations (``RingSetup.large_rotations``: the damped iteration needs an
    energy that the reduction writes for linear parts only).

    Raises
    ------
    ParameterError
        for pressures that are not positive and increasing.
    ConvergenceError
        if a load step does not converge.
    """
    pressures = _pressures(pressures_mpa)
    if options is None:
        linear = not fem.setup.large_rotations
        options = RING_OPTIONS if fem.setup.n_disks and linear else NewtonOptions()
    model = fem.model
    if load == "pressure":
        unit, nodal = fem.pressure_forces(1.0), fem.nodal_pressure_forces(1.0)
    elif load == "cord":
        tension = fem.cord_tension_n(1.0)
        unit, nodal = fem.cord_forces(tension), fem.nodal_cord_forces(tension)
    else:
        raise ParameterError(f"load must be 'pressure' or 'cord', got {load!r}")
    steps = np.arange(1, len(pressures) + 1, dtype=float)
    path = np.concatenate([[0.0], pressures])

    def external(step):
        return np.interp(step, np.arange(len(path)), path) * unit

    timings = Timings()
    results = solve(model, steps, fem.fixed, lambda step: np.zeros(len(fem.fixed)), external,
                    options, progress=progress, timings=timings)
    rest = np.zeros(model.n_dofs)
    forces = [fem.contact_forces(model.contact_states(rest))] + \
        [fem.contact_forces(s.contacts) for s in results]
    resultant = nodal.sum(axis=0)[None] * path[:, None]
    return RingCurve(
        pressure_mpa=path,
        cavity_area_mm2=np.array([fem.cavity_area()] + [fem.cavity_area(s.u) for s in results]),
        reference_area_mm2=fem.cavity_area(),
        contact_forces_n={k: np.array([f[k] for f in forces]) for k in forces[0]},
        reaction_n=np.vstack([np.zeros(len(fem.fixed))] + [s.reactions[fem.fixed]
                                                           for s in results]),
        resultant_n=resultant,
        symmetry_error=np.array([0.0] + [fem.symmetry_error(s.u) for s in results]),
        newton_iterations=np.array([0] + [s.iterations for s in results]),
        n_unknowns=fem.n_unknowns, timings=timings,
        fields=_frames(model, results, pressures) if keep_fields else None)


def write_ring(curve: RingCurve, out_dir, stem: str = "ring") -> list:
    """``<stem>.csv`` (the curve, B and every contact's force) and ``<stem>.pvd``."""
    from multiscale.fem._output import write_curve

    return write_curve(curve, out_dir, stem)


# ------------------------------------------------------------------ the DEM
@dataclass(frozen=True, eq=False)
class DemRingCurve(_CavityCurve):
    """The ring DEM along the same pressure ramp (first entry at rest).

    Attributes
    ----------
    pressure_mpa, cavity_area_mm2 : (n,)
        The pressure and the area inside the inner wall's centre-line (the DEM's B).
    reference_area_mm2 : float
    contact_forces_n : dict of (n,) arrays, ``"cell c-<wall>"`` as :class:`RingCurve`
    symmetry_error : (n,)
        The ring's nodes' departure from 16-fold symmetry, as :meth:`RingFem.symmetry_error`.
    fire_steps : (n,)
    description : dict
        :meth:`multiscale.ring.model.RingModel.describe`.
    """

    pressure_mpa: np.ndarray
    cavity_area_mm2: np.ndarray
    reference_area_mm2: float
    contact_forces_n: dict
    symmetry_error: np.ndarray
    fire_steps: np.ndarray
    description: dict


def _dem_symmetry(ring: Ring, x) -> float:
    n, m = ring.n_cells, ring.outer_segments
    disp = np.asarray(x)[: ring.n_nodes] - ring.nodes
    disp = disp - disp.mean(axis=0)  # the DEM's ring is free: its rigid motion left out
    turn = np.sum(ring.nodes[:, 0] * disp[:, 1] - ring.nodes[:, 1] * disp[:, 0]) / np.sum(
        ring.nodes ** 2)
    disp = disp - turn * np.column_stack([-ring.nodes[:, 1], ring.nodes[:, 0]])
    cells = [[c] + [n + m * c + i for i in range(m)] for c in range(n)]
    back = np.stack([disp[cells[c]] @ _rotation(-2.0 * math.pi * c / n).T for c in range(n)])
    scale = float(np.max(np.linalg.norm(disp, axis=1)))
    return float(np.max(np.linalg.norm(back - back[0], axis=2)) / max(scale, 1e-300))


def _dem_forces(model, x) -> dict[str, float]:
    ring = model.ring
    out = {f"cell {c}-{name}": 0.0 for c in np.unique(model.disk_cells)
           for name in WALL_NAMES}
    contacts = model.contacts(x)
    for (disk, _), wall, force in zip(contacts["pw"], contacts["pw_wall"], contacts["pw_force"],
                                      strict=True):
        cell = int(model.disk_cells[disk])
        name = WALL_NAMES[list(ring.cell_bonds[cell]).index(int(wall))]
        out[f"cell {cell}-{name}"] += float(force)
    return out


def dem_ring_ramp(diameter_mm: float, pressures_mpa, ring: Ring | None = None, stiffness=None,
                  progress: bool = False, hinge_at_neck: bool = False,
                  load: str = "pressure") -> DemRingCurve:
    """The ring DEM with one disk of ``diameter_mm`` per cell (0: empty) along the
    pressures (a hydrostatic pressure on the outer wall, :class:`multiscale.ring.loads.Load`;
    ``load="cord"``: the cord of tension T = P R h, as :meth:`RingFem.cord_tension_n`),
    from rest.

    The model is :meth:`multiscale.ring.model.RingModel.build` of the designed ring
    (no imperfection, no clearance: :class:`multiscale.ring.structure.AsBuilt`), the
    stiffness ``stiffness`` (default: the FEM calibration of the ring's parts),
    frictionless, each disk at the FEM's place (:attr:`RingSetup.disk_centre_mm`, on
    the cell's axis, on the inner wall).
    """
    from multiscale.ring.loads import Load
    from multiscale.ring.model import RingModel
    from multiscale.ring.ramp import quasi_static
    from multiscale.ring.structure import AsBuilt

    ring = Ring() if ring is None else ring
    pressures = _pressures(pressures_mpa)
    diameter = float(diameter_mm)
    fill = f"disk:{diameter!r}" if diameter > 0.0 else "empty"
    model = RingModel.build(ring, fill, stiffness=stiffness,
                            as_built=AsBuilt(imperfection_mm=0.0, disk_clearance_mm=0.0,
                                             hinge_at_neck=hinge_at_neck))
    x0 = model.initial_state()
    if model.n_disks:
        centre = RingSetup(diameter_mm=diameter, ring=ring).disk_centre_mm
        angles = 2.0 * math.pi * model.disk_cells / ring.n_cells
        x0[model.n_nodes: model.n_nodes + model.n_disks] = [
            _rotation(a) @ centre for a in angles]
    path = np.concatenate([[0.0], pressures])
    if load == "pressure":
        loads = [Load(pressure_mpa=float(p)) for p in path]
    elif load == "cord":
        loads = [Load(cord_tension_n=float(p) * float(ring.outer_radius) * float(ring.height))
                 for p in path]
    else:
        raise ParameterError(f"load must be 'pressure' or 'cord', got {load!r}")
    result = quasi_static(model, loads, x0=x0, progress=progress, label=f"DEM {fill}")
    forces = [_dem_forces(model, x) for x in result.states]
    return DemRingCurve(
        pressure_mpa=path, cavity_area_mm2=result.column("cavity_area_mm2"),
        reference_area_mm2=model.cavity_area(x0),
        contact_forces_n={k: np.array([f[k] for f in forces]) for k in forces[0]},
        symmetry_error=np.array([_dem_symmetry(ring, x) for x in result.states]),
        fire_steps=result.column("fire_steps"), description=model.describe())


# ---------------------------------------------------------------- comparison
@dataclass(frozen=True, eq=False)
class RingComparison:
    """FEM and DEM along the same pressures.

    Attributes
    ----------
    pressure_mpa : (n,)
    fem_strain, dem_strain, fem_b_mpa, dem_b_mpa : (n,)
    ratio : (n,) DEM B over FEM B
    unbuckled : (n,) bool
        Steps before the first at which either model leaves the ring's 16-fold symmetry
        by more than ``symmetry_tolerance`` (a wall has buckled); B is the local slope
        over these steps alone (nan after them), so that no fit reaches past the buckle.
    tolerance : float
    """

    pressure_mpa: np.ndarray
    fem_strain: np.ndarray
    dem_strain: np.ndarray
    fem_b_mpa: np.ndarray
    dem_b_mpa: np.ndarray
    ratio: np.ndarray
    unbuckled: np.ndarray
    tolerance: float

    @property
    def within(self) -> bool:
        """Whether B agrees within the tolerance at every loaded step before buckling."""
        loaded = self.unbuckled & (self.pressure_mpa > 0.0)
        return bool(loaded.any() and np.all(np.abs(self.ratio[loaded] - 1.0) <= self.tolerance))

    @property
    def worst(self) -> float:
        """The largest |DEM B / FEM B - 1| over the loaded, unbuckled steps."""
        loaded = self.unbuckled & (self.pressure_mpa > 0.0)
        return float(np.max(np.abs(self.ratio[loaded] - 1.0))) if loaded.any() else np.nan

    def rows(self) -> list[dict]:
        return [{"pressure_mpa": float(p), "fem_area_strain": float(a),
                 "dem_area_strain": float(b), "fem_B_mpa": float(c), "dem_B_mpa": float(d),
                 "dem_over_fem": float(r), "unbuckled": bool(u)}
                for p, a, b, c, d, r, u in zip(self.pressure_mpa, self.fem_strain,
                                               self.dem_strain, self.fem_b_mpa, self.dem_b_mpa,
                                               self.ratio, self.unbuckled, strict=True)]


def compare_ring(fem: RingCurve, dem: DemRingCurve, tolerance: float = 0.10,
                 symmetry_tolerance: float = 1e-3) -> RingComparison:
    """Both curves and their B, with the issue's check: B within ``tolerance`` over the
    pressures where no wall has buckled.

    Raises
    ------
    ParameterError
        if the two ramps are not at the same pressures.
    """
    if fem.pressure_mpa.shape != dem.pressure_mpa.shape or not np.allclose(
            fem.pressure_mpa, dem.pressure_mpa, rtol=1e-12, atol=0.0):
        raise ParameterError(f"the FEM and DEM ramps must share their pressures, got "
                             f"{fem.pressure_mpa.tolist()} and {dem.pressure_mpa.tolist()}")
    broken = (fem.symmetry_error > symmetry_tolerance) | (dem.symmetry_error > symmetry_tolerance)
    unbuckled = np.cumsum(broken) == 0
    kept = int(np.count_nonzero(unbuckled))  # B from the unbuckled steps alone
    b_fem, b_dem = (np.full(len(unbuckled), np.nan) for _ in range(2))
    b_fem[:kept] = _local_b(fem.pressure_mpa[:kept], fem.area_strain[:kept])
    b_dem[:kept] = _local_b(dem.pressure_mpa[:kept], dem.area_strain[:kept])
    return RingComparison(fem.pressure_mpa, fem.area_strain, dem.area_strain, b_fem, b_dem,
                          b_dem / b_fem, unbuckled, float(tolerance))


# ------------------------------------------------------------ hand estimates
def hand_estimate(ring: Ring | None = None, youngs_modulus_mpa: float = 3500.0,
                  diameter_mm: float = 0.0) -> dict:
    r"""B of the ring by hand, MPa: ``{"empty": B_0, "pinned": ..., "sprung": ...,
    "clamped": ...}`` (the last three with a disk in contact in every cell).

    **Empty ring**: the walls as bars (axial compliance :math:`c = \int_0^L dx/(E h t(x))`
    of the printed wall, necks included: :meth:`multiscale.geometry.Hinge.thickness_at`)
    with a rotational spring :math:`k_	heta/2` on every cell corner (two necks in series
    through the hub; :math:`k_	heta` the neck as a beam,
    :meth:`~multiscale.geometry.Hinge.beam_stiffness`), under the DEM's pressure
    (:math:`P h\,\partial A_{out}/\partial x` on the outer nodes). As pin-jointed bars
    the ring carries this load in its outer wall alone (a regular 48-gon under equal
    radial loads) and the cavity does not change: it shrinks only as far as the corner
    springs make the outer wall's symmetric mechanism (its joints moving out as its
    corners move in) push the radial walls, so B_0 measures those springs against the
    hoop's compliance. Solved as a linear frame (2 x 64 dofs, least squares for the
    rigid motions), :math:`\gamma = -\partial A_{cav}/\partial x \cdot u / A_{cav}`.

    **With a disk** (in contact with the outer wall's middle chord and the inner wall):
    the disk (rigid) props the middle chord at its middle, taking :math:`F = \tfrac58 P h
    L_m` (the middle support of a two-span beam under a uniform load), and presses the
    inner chord at its middle: a beam of span L bent by F sweeps
    :math:`\alpha F L^4/(E I)` of the cavity, with ``"pinned"``: :math:`\alpha = 5/384`,
    L node to node (the DEM's hinge, the softest); ``"clamped"``: :math:`1/384`, L between
    the necks' centres (the stiffest); ``"sprung"``: L between the necks' centres, each
    end on the neck's rotational spring :math:`k_\theta` (the hub held by the mirror
    symmetry),
    :math:`\alpha = 5/384 - \kappa/(96(2 + \kappa))`, :math:`\kappa = k_\theta L/(E I)`.
    The two compliances add (per unit P).
    """
    ring = Ring() if ring is None else ring
    e, h, t = float(youngs_modulus_mpa), float(ring.height), float(ring.wall_thickness)
    n = ring.n_cells
    nodes = ring.nodes
    hinge = ring.hinge
    k_theta = hinge.beam_stiffness(t, e, h)

    def area_gradient(loop):
        x = nodes[loop]
        grad = np.column_stack([0.5 * (np.roll(x[:, 1], -1) - np.roll(x[:, 1], 1)),
                                0.5 * (np.roll(x[:, 0], 1) - np.roll(x[:, 0], -1))])
        out = np.zeros_like(nodes)
        out[loop] = grad
        return out.ravel()

    compliance = []
    for length in ring.bond_lengths:
        x = np.linspace(0.0, float(length), 20001)
        thickness = hinge.thickness_at(t, np.minimum(x, length - x))
        compliance.append(_trapezoid(1.0 / (e * h * thickness), x))
    rigidity = np.asarray(ring.rigidity_matrix)
    stiffness = rigidity.T @ np.diag(1.0 / np.asarray(compliance)) @ rigidity
    for _, b, a, c in ring.joints:  # the corner angle at b between a and c
        row = np.zeros(2 * ring.n_nodes)
        for node, sign in ((a, -1.0), (c, 1.0)):
            v = nodes[node] - nodes[b]
            grad = sign * np.array([-v[1], v[0]]) / (v @ v)
            row[2 * node: 2 * node + 2] += grad
            row[2 * b: 2 * b + 2] -= grad
        stiffness += 0.5 * k_theta * np.outer(row, row)
    load = -h * area_gradient(np.arange(n, ring.n_nodes))  # P = 1 on the outer wall
    u = np.linalg.lstsq(stiffness, load, rcond=1e-12)[0]
    cavity = ring.cavity_area
    out = {"empty": -cavity / float(area_gradient(np.arange(n)) @ u)}
    if diameter_mm <= 0.0:
        return out
    middle = float(ring.bond_lengths[ring.middle_outer_bond(0)])
    span = float(ring.bond_lengths[ring.inner_bond(0)]) - 2.0 * hinge.neck_centre(t)
    ei = e * h * t ** 3 / 12.0
    kappa = k_theta * span / ei
    disk = 0.625 * h * middle  # F per unit P
    chord = float(ring.bond_lengths[ring.inner_bond(0)])
    for name, alpha, length in (("pinned", 5.0 / 384.0, chord),
                                ("sprung", 5.0 / 384.0 - kappa / (96.0 * (2.0 + kappa)), span),
                                ("clamped", 1.0 / 384.0, span)):
        swept = n * alpha * disk * length ** 4 / ei
        out[name] = 1.0 / (1.0 / out["empty"] + swept / cavity)
    return out


def hub_buckling_pressure(ring: Ring | None = None, k_theta_nmm_per_rad: float | None = None,
                          youngs_modulus_mpa: float = 3500.0) -> float:
    r"""The cord's equivalent pressure at which the ring's hubs give way, by hand, MPa.

    Under the cord the outer wall carries the hoop force :math:`N = T = P R h`. At a hub
    the wall turns through its neck, a distance d from the node on each side: a link of
    length 2d between two rotational springs :math:`k_\theta` under the compression N
    is stable while :math:`k_\theta \ge N d`, so the hubs turn (the outer wall's middle
    hubs move in, the corners out) at

    .. math:: P_c = \frac{k_\theta}{d R h}.

    ``k_theta_nmm_per_rad``: default the neck as a beam
    (:meth:`multiscale.geometry.Hinge.beam_stiffness`); R the ring's outer radius.
    """
    ring = Ring() if ring is None else ring
    t, h = float(ring.wall_thickness), float(ring.height)
    k = (ring.hinge.beam_stiffness(t, float(youngs_modulus_mpa), h)
         if k_theta_nmm_per_rad is None else float(k_theta_nmm_per_rad))
    return k / (ring.hinge.neck_centre(t) * float(ring.outer_radius) * h)


def _trapezoid(y, x) -> float:
    return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(x)))
