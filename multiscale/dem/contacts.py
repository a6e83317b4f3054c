"""Energy, forces and contact lists of disks among walls (loops over the kernels).

A system is a set of disks (centres, radii) and walls: segments between wall
nodes, all of one thickness. Which disk-disk and disk-wall pairs may interact is
given by candidate pair lists (all pairs by default), so that a ring's disks
touch only their own cell's disks and walls.

Forces on the wall nodes are returned too: a disk pressed on a segment at the
closest point ``c = a + s (b - a)`` pushes node ``a`` with ``(1 - s)`` and node
``b`` with ``s`` of the reaction, which is exactly minus the gradient of the
energy with respect to the nodes.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np
from numba import njit

from multiscale._validate import finite_number, nonnegative_length
from multiscale.dem.potentials import (
    add_wall_force,
    disk_wall,
    repulsive_energy,
    repulsive_force,
)
from multiscale.errors import ParameterError

__all__ = [
    "Contacts",
    "DiskSystem",
    "Potential",
    "Walls",
    "all_pairs",
    "contacts",
    "disk_wall_pairs",
    "energy",
    "energy_and_forces",
]


@dataclass(frozen=True)
class Potential:
    """Contact law: energies ``eps_pp`` (disk-disk), ``eps_pb`` (disk-wall) and exponent ``alpha``.

    In the ring model (mm, N) ``eps`` is in N mm, ``eps_pp = k_pp sigma^2`` for a
    linear spring of stiffness ``k_pp`` (N/mm).
    """

    eps_pp: float = 1.0
    eps_pb: float = 1.0
    alpha: float = 2.0

    def __post_init__(self):
        for name in ("eps_pp", "eps_pb"):
            value = finite_number(name, getattr(self, name))
            if value <= 0.0:
                raise ParameterError(f"{name} must be > 0, got {value!r}")
            object.__setattr__(self, name, value)
        alpha = finite_number("alpha", self.alpha)
        if alpha <= 1.0:
            raise ParameterError(
                f"alpha must be > 1 for a repulsive force that vanishes at contact, got {alpha!r}"
            )
        object.__setattr__(self, "alpha", alpha)


@dataclass(frozen=True, eq=False)
class Walls:
    """Wall segments between nodes, of one thickness (mm).

    Attributes
    ----------
    nodes : (M, 2) array
        Centre-line end points.
    segments : (S, 2) int array
        Node indices of each segment.
    thickness : float
        Wall thickness; disks see the faces at ``thickness / 2`` from the centre-line.
    """

    nodes: np.ndarray
    segments: np.ndarray
    thickness: float = 0.0

    def __post_init__(self):
        nodes = np.array(self.nodes, dtype=float).reshape(-1, 2)
        segments = np.array(self.segments, dtype=np.int64).reshape(-1, 2)
        if segments.size and (segments.min() < 0 or segments.max() >= len(nodes)):
            raise ParameterError(
                f"wall segments refer to nodes outside 0..{len(nodes) - 1}: "
                f"{segments.min()}..{segments.max()}"
            )
        object.__setattr__(self, "nodes", nodes)
        object.__setattr__(self, "segments", segments)
        object.__setattr__(
            self, "thickness", nonnegative_length("wall thickness", self.thickness)
        )

    @classmethod
    def of_cell(cls, cell) -> Walls:
        """The walls of a :class:`multiscale.geometry.Cell`."""
        return cls(cell.wall_nodes, cell.wall_segments, cell.wall_thickness)

    def moved(self, nodes: np.ndarray) -> Walls:
        """The same walls with the nodes at new positions."""
        return Walls(nodes, self.segments, self.thickness)


def all_pairs(n_disks: int) -> np.ndarray:
    """Every disk pair ``(j, k)``, ``j < k``; shape (n (n - 1) / 2, 2)."""
    j, k = np.triu_indices(n_disks, 1)
    return np.stack([j, k], axis=1).astype(np.int64)


def disk_wall_pairs(n_disks: int, n_segments: int) -> np.ndarray:
    """Every (disk, segment) pair; shape (n_disks * n_segments, 2)."""
    d, s = np.meshgrid(np.arange(n_disks), np.arange(n_segments), indexing="ij")
    return np.stack([d.ravel(), s.ravel()], axis=1).astype(np.int64)


class DiskSystem(NamedTuple):
    """Disks among fixed walls as the compiled kernels read them (see :func:`disk_system`).

    Attributes
    ----------
    radii : (n,) float array
    nodes : (m, 2) float array
        Wall nodes (fixed).
    segments : (S, 2) int array
    half_thickness : float
        Half the wall thickness.
    pp, pw : (P, 2), (Q, 2) int arrays
        Candidate disk pairs and (disk, segment) pairs.
    eps_pp, eps_pb, alpha : float
        The contact law (:class:`Potential`).
    node_forces : (m, 2) float array
        Scratch for the reactions on the wall nodes, which a relaxation does not read.
    """

    radii: np.ndarray
    nodes: np.ndarray
    segments: np.ndarray
    half_thickness: float
    pp: np.ndarray
    pw: np.ndarray
    eps_pp: float
    eps_pb: float
    alpha: float
    node_forces: np.ndarray


# --------------------------------------------------------------------- kernels
@njit(cache=True)
def accumulate(pos, f_disk, radii, nodes, segments, half_thickness, pp, pw, eps_pp, eps_pb,
               alpha, f_node):
    """Add the forces of all candidate contacts to ``f_disk``/``f_node``; return the energy.

    ``f_disk`` (n, 2) and ``f_node`` (m, 2) are added to, not cleared. After
    ``pos, f_disk`` come the fields of a :class:`DiskSystem`, in order: this is
    the system's forces in :func:`multiscale.dem.fire.fire_loop`.
    """
    energy = 0.0
    for c in range(pp.shape[0]):
        j, k = pp[c, 0], pp[c, 1]
        dx = pos[j, 0] - pos[k, 0]
        dy = pos[j, 1] - pos[k, 1]
        sigma = radii[j] + radii[k]
        r2 = dx * dx + dy * dy
        if r2 >= sigma * sigma:
            continue
        r = np.sqrt(r2)
        overlap = 1.0 - r / sigma
        energy += repulsive_energy(overlap, eps_pp, alpha)
        if r > 0.0:
            f = repulsive_force(overlap, eps_pp, sigma, alpha) / r
            f_disk[j, 0] += f * dx
            f_disk[j, 1] += f * dy
            f_disk[k, 0] -= f * dx
            f_disk[k, 1] -= f * dy
    for c in range(pw.shape[0]):
        j, w = pw[c, 0], pw[c, 1]
        a, b, s, dx, dy, dist, gap = disk_wall(pos, j, nodes, segments, w, half_thickness)
        if gap >= radii[j]:
            continue
        overlap = 1.0 - gap / radii[j]
        energy += repulsive_energy(overlap, eps_pb, alpha)
        if dist > 0.0:
            f = repulsive_force(overlap, eps_pb, radii[j], alpha) / dist
            add_wall_force(f_disk, j, f_node, a, b, s, f * dx, f * dy)
    return energy


@njit(cache=True)
def overlap_mask(pos, radii, nodes, segments, half_thickness, pp, pw):
    """Which candidate pairs overlap: ``(P + Q,)`` bools, disk pairs first."""
    mask = np.zeros(pp.shape[0] + pw.shape[0], dtype=np.bool_)
    for c in range(pp.shape[0]):
        j, k = pp[c, 0], pp[c, 1]
        d2 = (pos[j, 0] - pos[k, 0]) ** 2 + (pos[j, 1] - pos[k, 1]) ** 2
        mask[c] = d2 < (radii[j] + radii[k]) ** 2
    for c in range(pw.shape[0]):
        gap = disk_wall(pos, pw[c, 0], nodes, segments, pw[c, 1], half_thickness)[6]
        j = pw[c, 0]
        mask[pp.shape[0] + c] = gap < radii[j]
    return mask


@njit(cache=True)
def pair_terms(pos, radii, nodes, segments, half_thickness, pp, pw, eps_pp, eps_pb, alpha):
    """Per-candidate overlap, force magnitude, unit normal, arm and segment parameter."""
    n_pp, n_pw = pp.shape[0], pw.shape[0]
    pp_out = np.zeros((n_pp, 6))  # overlap, force, nx, ny, r, energy
    pw_out = np.zeros((n_pw, 7))  # overlap, force, nx, ny, gap, energy, s
    for c in range(n_pp):
        j, k = pp[c, 0], pp[c, 1]
        dx = pos[j, 0] - pos[k, 0]
        dy = pos[j, 1] - pos[k, 1]
        sigma = radii[j] + radii[k]
        r = np.sqrt(dx * dx + dy * dy)
        overlap = 1.0 - r / sigma
        pp_out[c, 0] = overlap
        pp_out[c, 4] = r
        if overlap > 0.0:
            pp_out[c, 1] = repulsive_force(overlap, eps_pp, sigma, alpha)
            pp_out[c, 5] = repulsive_energy(overlap, eps_pp, alpha)
        if r > 0.0:
            pp_out[c, 2] = dx / r
            pp_out[c, 3] = dy / r
    for c in range(n_pw):
        j, w = pw[c, 0], pw[c, 1]
        a, b, s, dx, dy, dist, gap = disk_wall(pos, j, nodes, segments, w, half_thickness)
        overlap = 1.0 - gap / radii[j]
        pw_out[c, 0] = overlap
        pw_out[c, 4] = gap
        pw_out[c, 6] = s
        if overlap > 0.0:
            pw_out[c, 1] = repulsive_force(overlap, eps_pb, radii[j], alpha)
            pw_out[c, 5] = repulsive_energy(overlap, eps_pb, alpha)
        if dist > 0.0:
            pw_out[c, 2] = dx / dist
            pw_out[c, 3] = dy / dist
    return pp_out, pw_out


# -------------------------------------------------------------------- wrappers
def prepare_system(positions, radii, walls, pp_pairs, pw_pairs):
    """Contiguous arrays for the kernels; all candidate pairs where none are given."""
    positions = np.ascontiguousarray(positions, dtype=float).reshape(-1, 2)
    radii = np.ascontiguousarray(radii, dtype=float).reshape(-1)
    if len(radii) != len(positions):
        raise ParameterError(
            f"{len(positions)} disk positions but {len(radii)} radii; give one radius per disk"
        )
    if walls is None:
        walls = Walls(np.zeros((0, 2)), np.zeros((0, 2), dtype=np.int64), 0.0)
    if pp_pairs is None:
        pp_pairs = all_pairs(len(radii))
    if pw_pairs is None:
        pw_pairs = disk_wall_pairs(len(radii), len(walls.segments))
    pp_pairs = np.ascontiguousarray(pp_pairs, dtype=np.int64).reshape(-1, 2)
    pw_pairs = np.ascontiguousarray(pw_pairs, dtype=np.int64).reshape(-1, 2)
    return positions, radii, walls, pp_pairs, pw_pairs


def disk_system(radii, walls: Walls, potential: Potential, pp_pairs, pw_pairs) -> DiskSystem:
    """The :class:`DiskSystem` of arrays from :func:`prepare_system`."""
    return DiskSystem(radii, walls.nodes, walls.segments, 0.5 * walls.thickness, pp_pairs,
                      pw_pairs, potential.eps_pp, potential.eps_pb, potential.alpha,
                      np.zeros_like(walls.nodes))


@dataclass(frozen=True, eq=False)
class EnergyForces:
    """Energy and forces of a configuration.

    Attributes
    ----------
    energy : float
    disk_forces : (n, 2) array
    node_forces : (m, 2) array
        Reactions of the disk-wall contacts on the wall nodes.
    """

    energy: float
    disk_forces: np.ndarray
    node_forces: np.ndarray


def energy_and_forces(positions, radii, walls: Walls | None, potential: Potential,
                      pp_pairs=None, pw_pairs=None) -> EnergyForces:
    """Energy and forces (minus its gradient) on disks and wall nodes.

    Parameters
    ----------
    positions : (n, 2) array
    radii : (n,) array
    walls : Walls or None
    potential : Potential
    pp_pairs : (P, 2) int array, optional
        Candidate disk pairs; all pairs by default.
    pw_pairs : (Q, 2) int array, optional
        Candidate (disk, segment) pairs; all by default.
    """
    positions, radii, walls, pp, pw = prepare_system(positions, radii, walls, pp_pairs, pw_pairs)
    f_disk = np.zeros_like(positions)
    f_node = np.zeros_like(walls.nodes)
    u = accumulate(positions, f_disk, radii, walls.nodes, walls.segments, 0.5 * walls.thickness,
                   pp, pw, potential.eps_pp, potential.eps_pb, potential.alpha, f_node)
    return EnergyForces(float(u), f_disk, f_node)


def energy(positions, radii, walls: Walls | None, potential: Potential,
           pp_pairs=None, pw_pairs=None) -> float:
    """Total contact energy of a configuration (see :func:`energy_and_forces`)."""
    return energy_and_forces(positions, radii, walls, potential, pp_pairs, pw_pairs).energy


@dataclass(frozen=True, eq=False)
class Contacts:
    """The contacts of a configuration (only pairs that overlap).

    Disk-disk contact ``c`` joins disks ``pp_pairs[c] = (j, k)``; ``pp_normals`` is
    the unit vector from k to j, ``pp_forces`` the magnitude of the repulsion
    (force on j is ``+pp_forces * pp_normals``), ``pp_distances`` the centre
    distance. Disk-wall contact ``c`` joins disk ``pw_pairs[c, 0]`` and segment
    ``pw_pairs[c, 1]``; ``pw_normals`` points from the wall to the disk,
    ``pw_gaps`` is the distance from the disk's centre to the wall's face and
    ``pw_points`` the contact point on the face.
    """

    pp_pairs: np.ndarray
    pp_overlaps: np.ndarray
    pp_forces: np.ndarray
    pp_normals: np.ndarray
    pp_distances: np.ndarray
    pp_energies: np.ndarray
    pw_pairs: np.ndarray
    pw_overlaps: np.ndarray
    pw_forces: np.ndarray
    pw_normals: np.ndarray
    pw_gaps: np.ndarray
    pw_points: np.ndarray
    pw_energies: np.ndarray
    pw_segment_parameters: np.ndarray
    n_disks: int = field(default=0)

    @property
    def energy(self) -> float:
        return float(self.pp_energies.sum() + self.pw_energies.sum())

    def coordination(self) -> np.ndarray:
        """Number of contacts (disks and walls) of each disk, shape (n_disks,)."""
        z = np.zeros(self.n_disks, dtype=np.int64)
        np.add.at(z, self.pp_pairs.ravel(), 1)
        np.add.at(z, self.pw_pairs[:, 0], 1)
        return z

    def network(self) -> tuple[frozenset, frozenset]:
        """The contact network as sets: disk pairs ``(j, k)`` and ``(disk, segment)``."""
        return (frozenset(map(tuple, self.pp_pairs.tolist())),
                frozenset(map(tuple, self.pw_pairs.tolist())))


def contacts(positions, radii, walls: Walls | None, potential: Potential,
             pp_pairs=None, pw_pairs=None) -> Contacts:
    """List the overlapping pairs with their overlaps, forces and geometry."""
    positions, radii, walls, pp, pw = prepare_system(positions, radii, walls, pp_pairs, pw_pairs)
    pp_out, pw_out = pair_terms(positions, radii, walls.nodes, walls.segments,
                                 0.5 * walls.thickness, pp, pw, potential.eps_pp,
                                 potential.eps_pb, potential.alpha)
    on_pp = pp_out[:, 0] > 0.0
    on_pw = pw_out[:, 0] > 0.0
    pw_normals = pw_out[on_pw, 2:4]
    gaps = pw_out[on_pw, 4]
    points = positions[pw[on_pw, 0]] - gaps[:, None] * pw_normals
    return Contacts(
        pp_pairs=pp[on_pp], pp_overlaps=pp_out[on_pp, 0], pp_forces=pp_out[on_pp, 1],
        pp_normals=pp_out[on_pp, 2:4], pp_distances=pp_out[on_pp, 4],
        pp_energies=pp_out[on_pp, 5],
        pw_pairs=pw[on_pw], pw_overlaps=pw_out[on_pw, 0], pw_forces=pw_out[on_pw, 1],
        pw_normals=pw_normals, pw_gaps=gaps, pw_points=points, pw_energies=pw_out[on_pw, 5],
        pw_segment_parameters=pw_out[on_pw, 6], n_disks=len(radii),
    )
