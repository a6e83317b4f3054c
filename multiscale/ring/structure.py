r"""The ring's walls as built: beams split into segments, hinges, and an imperfect rest state.

Each wall of a :class:`multiscale.geometry.Ring` (an axial bond between two nodes
there) becomes a beam of ``n_w = ceil(L_w / segment_length_mm)`` equal straight
segments. The discrete beam (a chain of axial springs with rotational springs
between consecutive segments) has the energy

.. math::

    \Pi_w = \sum_s \frac{E_w A}{2 \ell_s} (\ell_s - \ell^0_s)^2
          + \sum_i \frac{E_w I}{2 \bar\ell_i} (\theta_i - \theta^0_i)^2,
    \qquad A = t h, \quad I = \frac{h t^3}{12},

with :math:`\bar\ell_i` the mean length of the two segments that meet at interior
node i: the standard finite-difference beam, which converges to Euler-Bernoulli
bending as :math:`O(\ell^2)` (e.g. Audoly & Pomeau, *Elasticity and Geometry*,
2010, ch. 3). At every node of the ring (a cell corner) a flexure hinge acts on the
angle between the first segments of the two walls of that corner, with the
rotational stiffness :math:`k_\theta` of the printed neck.

*As built*: the stress-free geometry is the designed one with every ring node moved
by a seeded random vector (independent normal components of standard deviation
``amplitude / sqrt(2)``, so the RMS displacement is ``amplitude``); the walls are
straight between the moved nodes, and rest lengths and rest angles are those of
the moved geometry (a printing and assembly tolerance, not a load). Amplitude 0
is the perfect ring.

Node numbering: the ring's nodes first (same indices as :attr:`Ring.nodes`), then
the interior nodes of wall 0, wall 1, ... in order from the wall's first node to
its second.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from multiscale._validate import integer_at_least, nonnegative_length, positive
from multiscale.errors import GeometryError, ParameterError
from multiscale.geometry import DISK_CLEARANCE_MM, Ring

__all__ = ["DEFAULT_IMPERFECTION_MM", "DEFAULT_SEGMENT_MM", "AsBuilt", "Imperfection",
           "WallStructure"]


@dataclass(frozen=True)
class Imperfection:
    """How the ring as built departs from the design.

    Attributes
    ----------
    amplitude_mm : float
        RMS displacement of the ring's nodes in the stress-free state, mm (0: perfect).
    seed : int
        Seed of the displacements (recorded in every output).
    """

    amplitude_mm: float = 0.0
    seed: int = 0

    def __post_init__(self):
        object.__setattr__(self, "amplitude_mm",
                           nonnegative_length("amplitude_mm", self.amplitude_mm))
        object.__setattr__(self, "seed", integer_at_least("seed", self.seed, 0))

    def displacements(self, n_nodes: int) -> np.ndarray:
        """The seeded node displacements, (n_nodes, 2) mm."""
        if self.amplitude_mm == 0.0:
            return np.zeros((n_nodes, 2))
        rng = np.random.default_rng(np.random.SeedSequence(self.seed))
        return rng.normal(scale=self.amplitude_mm / math.sqrt(2.0), size=(n_nodes, 2))


#: Default segment length of the beams, mm: halving it changes the 7-particle ring's B
#: under the cord by 0.5 % (0.07 MPa; tests/ring/test_beams.py).
DEFAULT_SEGMENT_MM = 10.0
#: A hub's stiffness against turning one stub relative to another, in units of
#: :math:`E A d` (:func:`_neck_hinges`): 1, a hub as stiff across as its stubs are along.
HUB_RIGIDITY = 1.0
#: Default RMS imperfection of the as-built ring, mm: of the order of a printing and
#: assembly tolerance (FDM with a 0.4 mm nozzle prints to about +-0.2-0.3 mm).
DEFAULT_IMPERFECTION_MM = 0.3


@dataclass(frozen=True)
class AsBuilt:
    """How the model represents the ring as built.

    Attributes
    ----------
    segment_length_mm : float or None
        Beam segments of at most this length (None: every wall one axial bond, no
        bending: the ideal ring of hinged bars).
    imperfection_mm : float
        RMS displacement of the stress-free ring's nodes, mm (0: perfect).
    seed : int
        Seed of the imperfection (recorded in every output).
    disk_clearance_mm : float
        Disks are printed smaller in diameter by this (the export's clearance).
    wall_contact : bool
        Walls touch (node-to-segment penalty) instead of passing through each other.
    hinge_hubs : bool
        The hinges as printed: a neck at every wall end on a freely turning hub
        (:func:`_hub_hinges`; a corner of two walls is two necks in series); else one
        spring of one neck's stiffness per cell corner (the hinged-bar model).
    hinge_at_neck : bool
        With ``hinge_hubs``: each neck turns where it is printed, at the neck's centre
        (:meth:`multiscale.geometry.Hinge.neck_centre`, 4.28 mm from the node on the
        default ring), on a rigid stub of the hub (:func:`_neck_hinges`); else (the
        default) at the node, the hub a point. Not the default yet: with it the one-cell
        DEM comes near the cell FEM, but the ring under the cord collapses at
        0.035-0.045 MPa (docs/fem.md).
    """

    segment_length_mm: float | None = DEFAULT_SEGMENT_MM
    imperfection_mm: float = DEFAULT_IMPERFECTION_MM
    seed: int = 0
    disk_clearance_mm: float = DISK_CLEARANCE_MM
    wall_contact: bool = True
    hinge_hubs: bool = True
    hinge_at_neck: bool = False

    def __post_init__(self):
        if self.segment_length_mm is not None:
            object.__setattr__(self, "segment_length_mm",
                               positive("segment_length_mm", self.segment_length_mm, "mm"))
        object.__setattr__(self, "imperfection_mm",
                           nonnegative_length("imperfection_mm", self.imperfection_mm))
        object.__setattr__(self, "seed", integer_at_least("seed", self.seed, 0))
        object.__setattr__(self, "disk_clearance_mm",
                           nonnegative_length("disk_clearance_mm", self.disk_clearance_mm))
        object.__setattr__(self, "wall_contact", bool(self.wall_contact))
        object.__setattr__(self, "hinge_hubs", bool(self.hinge_hubs))
        object.__setattr__(self, "hinge_at_neck", bool(self.hinge_at_neck))

    @classmethod
    def ideal(cls) -> AsBuilt:
        """The idealised ring: walls as axial bonds, perfect, disks as enumerated, no
        wall contact (the model before walls bent)."""
        return cls(None, 0.0, 0, 0.0, False, False, False)

    @property
    def imperfection(self) -> Imperfection:
        return Imperfection(self.imperfection_mm, self.seed)

    @property
    def beams(self) -> bool:
        return self.segment_length_mm is not None

    def to_dict(self) -> dict:
        out = {"segment_length_mm": self.segment_length_mm,
               "imperfection_mm": self.imperfection_mm, "seed": self.seed,
               "disk_clearance_mm": self.disk_clearance_mm, "wall_contact": self.wall_contact,
               "hinge_hubs": self.hinge_hubs}
        if self.hinge_at_neck:  # (records of hinges at the node keep the keys of before)
            out["hinge_at_neck"] = True
        return out

    @classmethod
    def from_dict(cls, data: dict) -> AsBuilt:
        from multiscale._validate import dataclass_from_mapping

        # a record written before the necks had their printed place had them at the node
        data = {"hinge_at_neck": False, **data}
        return dataclass_from_mapping(cls, data, "as-built record", error=ParameterError)

    @property
    def printed_necks(self) -> bool:
        """The necks turn at their printed place (beams, hubs and ``hinge_at_neck``)."""
        return self.hinge_hubs and self.hinge_at_neck and self.beams


def _angle(x, joints):
    """Signed angle at ``joints[:, 0]`` from ``joints[:, 1]`` to ``joints[:, 2]``, rad."""
    a = x[joints[:, 1]] - x[joints[:, 0]]
    b = x[joints[:, 2]] - x[joints[:, 0]]
    return np.arctan2(a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0], np.sum(a * b, axis=1))


@dataclass(frozen=True, eq=False)
class WallStructure:
    """The walls of ``ring`` as segmented beams with hinges, in their as-built rest state.

    Build with :meth:`build`. All arrays are read-only.

    Attributes
    ----------
    ring : Ring
    segment_length_mm : float
        Target segment length; wall w has ``ceil(L_w / segment_length_mm)`` segments.
    imperfection : Imperfection
    rest_nodes_mm : (N, 2) array
        Stress-free node positions (ring nodes, then interior nodes).
    bonds : (S, 2) int array
        The segments' nodes.
    segment_wall : (S,) int array
        The ring wall (bond of :attr:`Ring.bonds`) each segment belongs to.
    wall_nodes : tuple of (n_w + 1,) int arrays
        The nodes along each wall, first to second node of the ring's bond.
    joints : (J, 3) int array
        Rows ``(node, previous, next)`` of every angle spring: the hinges first
        (one per cell corner, :attr:`Ring.joints` order), then the bending joints.
    n_hinges : int
        The first ``n_hinges`` joints are hinges.
    hinge_share : (n_hinges,) array
        Each hinge's stiffness over one neck's ``k_theta`` (1 per cell corner; ``1/m``
        per pair of the m walls at a node with hubs; 1 per neck at its printed place).
    neck_offset_mm : float
        Distance from a ring node to the necks of its walls (0: the hinges act at the
        node). When > 0 every wall's second and second-to-last nodes are its necks, and
        the ``n_hub_joints`` joints after the hinges hold each hub's stubs rigidly
        together (:func:`_neck_hinges`).
    n_hub_joints : int
    """

    ring: Ring
    segment_length_mm: float
    imperfection: Imperfection
    rest_nodes_mm: np.ndarray
    bonds: np.ndarray
    segment_wall: np.ndarray
    wall_nodes: tuple
    joints: np.ndarray
    n_hinges: int
    hinge_share: np.ndarray
    neck_offset_mm: float = 0.0
    n_hub_joints: int = 0

    @classmethod
    def build(cls, ring: Ring, segment_length_mm: float | None = None,
              imperfection: Imperfection | None = None, hubs: bool = False,
              necks: bool = False) -> WallStructure:
        """Split every wall of ``ring`` into segments of at most ``segment_length_mm``.

        ``None`` keeps every wall one segment (no bending: the axial-bond ring).
        ``hubs``: the hinges as printed, one neck per wall end around a hub that turns
        freely (:func:`_hub_hinges`); else one angle spring per cell corner.
        ``necks`` (with ``hubs`` and beams): each neck at its printed place, the hub a
        rigid body out to it (:func:`_neck_hinges`).
        """
        imperfection = Imperfection() if imperfection is None else imperfection
        if segment_length_mm is None:
            segment_length_mm = math.inf
        else:
            segment_length_mm = positive("segment_length_mm", segment_length_mm, "mm")
        moved = np.asarray(ring.nodes, dtype=float) + imperfection.displacements(ring.n_nodes)
        design_lengths = np.asarray(ring.bond_lengths)
        necks = bool(necks and hubs and not math.isinf(segment_length_mm))
        offset = ring.hinge.neck_centre(ring.wall_thickness) if necks else 0.0
        if necks and design_lengths.min() <= 2.0 * offset + 1e-9:
            raise GeometryError(
                f"a wall of {design_lengths.min():.4g} mm is too short for a neck "
                f"{offset:.4g} mm from each end; use longer walls or a hinge nearer the node")
        counts = [1 if math.isinf(segment_length_mm) else max(1, math.ceil(
                      (L - 2.0 * offset) / segment_length_mm - 1e-9))
                  for L in design_lengths]
        if sum(counts) > 200_000:
            raise ParameterError(
                f"segment_length_mm = {segment_length_mm:g} mm splits the walls into "
                f"{sum(counts)} segments, beyond the supported 200000; use a longer segment")
        nodes = [moved]
        next_node = ring.n_nodes
        bonds, segment_wall, wall_nodes = [], [], []
        for w, ((a, b), n) in enumerate(zip(ring.bonds, counts, strict=True)):
            # fractions along the moved wall: the necks (if any) and the beam between
            length = float(np.hypot(*(moved[b] - moved[a])))
            lo = offset / length
            s = lo + (1.0 - 2.0 * lo) * np.arange(0 if necks else 1, n + necks)[:, None] / n
            interior = moved[a] + s * (moved[b] - moved[a])
            chain = np.concatenate([[a], next_node + np.arange(len(s)), [b]]).astype(np.int64)
            next_node += len(s)
            nodes.append(interior)
            wall_nodes.append(_readonly(chain))
            bonds.append(np.stack([chain[:-1], chain[1:]], axis=1))
            segment_wall.append(np.full(len(chain) - 1, w, dtype=np.int64))
        rest = np.vstack(nodes)
        bonds = np.vstack(bonds).astype(np.int64)
        hub_joints = []
        if necks:
            hinges, share, hub_joints = _neck_hinges(ring, wall_nodes)
        elif hubs:
            hinges, share = _hub_hinges(ring, wall_nodes)
        else:
            # one angle spring per cell corner (node, previous, next)
            hinges = [(node, _neighbour(ring, wall_nodes, node, prev),
                       _neighbour(ring, wall_nodes, node, nxt))
                      for _cell, node, prev, nxt in np.asarray(ring.joints)]
            share = np.ones(len(hinges))
        bending = [(chain[i], chain[i - 1], chain[i + 1])
                   for chain in wall_nodes for i in range(1 + necks, len(chain) - 1 - necks)]
        joints = np.array(hinges + hub_joints + bending, dtype=np.int64).reshape(-1, 3)
        structure = cls(ring, float(segment_length_mm), imperfection, _readonly(rest),
                        _readonly(bonds), _readonly(np.concatenate(segment_wall)),
                        tuple(wall_nodes), _readonly(joints), len(hinges),
                        _readonly(np.asarray(share, dtype=float)), offset, len(hub_joints))
        structure._check_rest_state()
        return structure

    # ------------------------------------------------------------------ counts
    @property
    def n_nodes(self) -> int:
        return len(self.rest_nodes_mm)

    @property
    def n_segments(self) -> int:
        return len(self.bonds)

    @property
    def segments_per_wall(self) -> np.ndarray:
        """Number of segments of each ring wall, (n_bonds,)."""
        return np.array([len(c) - 1 for c in self.wall_nodes])

    # -------------------------------------------------------------- rest state
    @cached_property
    def rest_lengths_mm(self) -> np.ndarray:
        d = self.rest_nodes_mm[self.bonds[:, 1]] - self.rest_nodes_mm[self.bonds[:, 0]]
        return _readonly(np.hypot(d[:, 0], d[:, 1]))

    @cached_property
    def rest_angles(self) -> np.ndarray:
        """Stress-free angle of every joint, rad (``atan2`` convention of the kernels)."""
        return _readonly(_angle(self.rest_nodes_mm, self.joints))

    @cached_property
    def bending_lengths_mm(self) -> np.ndarray:
        """Mean length of the two segments at each bending joint,
        (J - n_hinges - n_hub_joints,) mm."""
        x = self.rest_nodes_mm
        j = self.joints[self.n_hinges + self.n_hub_joints:]
        a = np.hypot(*(x[j[:, 1]] - x[j[:, 0]]).T)
        b = np.hypot(*(x[j[:, 2]] - x[j[:, 0]]).T)
        return _readonly(0.5 * (a + b))

    def joint_stiffness(self, k_theta_nmm_per_rad: float, bending_rigidity_nmm2: float
                        ) -> np.ndarray:
        """Rotational stiffness of every joint, N mm/rad: k_theta, then the hubs' (rigid:
        :func:`_neck_hinges`), then E I / mean length."""
        k = np.empty(len(self.joints))
        h, n_hub = self.n_hinges, self.n_hub_joints
        k[:h] = k_theta_nmm_per_rad * self.hinge_share
        t = self.ring.wall_thickness
        k[h:h + n_hub] = HUB_RIGIDITY * 12.0 * bending_rigidity_nmm2 * self.neck_offset_mm / t**2
        k[h + n_hub:] = bending_rigidity_nmm2 / self.bending_lengths_mm
        return k

    # ----------------------------------------------------------------- loops
    def _loop(self, ring_nodes) -> np.ndarray:
        """The full node loop through ``ring_nodes`` (a closed loop of ring nodes)."""
        out = []
        v = len(ring_nodes)
        for i in range(v):
            a, b = ring_nodes[i], ring_nodes[(i + 1) % v]
            out.extend(self._wall_between(a, b)[:-1])
        return _readonly(np.array(out, dtype=np.int64))

    def _wall_between(self, a: int, b: int) -> np.ndarray:
        w = self._wall_index[(min(a, b), max(a, b))]
        chain = self.wall_nodes[w]
        return chain if chain[0] == a else chain[::-1]

    @cached_property
    def _wall_index(self) -> dict:
        return {(min(a, b), max(a, b)): w for w, (a, b) in enumerate(np.asarray(self.ring.bonds))}

    @cached_property
    def cell_loops(self) -> tuple[np.ndarray, ...]:
        """Each cell's node loop through all its wall nodes, counter-clockwise."""
        return tuple(self._loop(loop) for loop in self.ring.cell_nodes)

    @cached_property
    def cell_segments(self) -> tuple[np.ndarray, ...]:
        """The segments of each cell's walls."""
        out = []
        for walls in self.ring.cell_bonds:
            out.append(_readonly(np.flatnonzero(np.isin(self.segment_wall, walls))))
        return tuple(out)

    @cached_property
    def cavity_loop(self) -> np.ndarray:
        """Nodes of the inner wall (the cavity's boundary), counter-clockwise."""
        return self._loop(list(range(self.ring.n_cells)))

    @cached_property
    def outer_loop(self) -> np.ndarray:
        """Nodes of the outer wall, counter-clockwise (the cord wraps their hull)."""
        n = self.ring.n_cells
        return self._loop(list(range(n, self.ring.n_nodes)))

    def segments_of_wall(self, w: int) -> np.ndarray:
        """The segments of ring wall ``w``, in order along it."""
        return np.flatnonzero(self.segment_wall == w)

    # ------------------------------------------------------------ contacts
    @cached_property
    def node_neighbours(self) -> tuple[np.ndarray, np.ndarray]:
        """CSR ``(offsets, neighbours)`` of the segment graph (nodes joined by a segment)."""
        n = self.n_nodes
        pairs = np.vstack([self.bonds, self.bonds[:, ::-1]])
        order = np.lexsort((pairs[:, 1], pairs[:, 0]))
        pairs = pairs[order]
        offsets = np.searchsorted(pairs[:, 0], np.arange(n + 1))
        return _readonly(offsets.astype(np.int64)), _readonly(pairs[:, 1].astype(np.int64))

    def _check_rest_state(self):
        """Walls of the stress-free state must not already touch (but where they are joined)."""
        from multiscale.ring._wall_contact import closest_node_segment

        offsets, neigh = self.node_neighbours
        i, s, d = closest_node_segment(self.rest_nodes_mm, self.bonds, offsets, neigh)
        t = self.ring.wall_thickness
        if i >= 0 and d < t:
            raise GeometryError(
                f"walls touch in the stress-free ring: node {i} is {d:.3g} mm from segment {s} "
                f"(walls {t:g} mm thick); use a smaller imperfection amplitude "
                f"(now {self.imperfection.amplitude_mm:g} mm) or thinner walls")


def _hub_hinges(ring: Ring, wall_nodes) -> tuple[list, np.ndarray]:
    r"""The printed hinges: at a node where m walls meet, each wall ends in a neck of
    rotational stiffness :math:`k_\theta` (the FEM's printed neck) on a hub that turns
    freely, so the energy is :math:`\tfrac12 k_\theta \sum_i (\psi_i - \bar\psi)^2`
    over the walls' turns :math:`\psi_i` with the hub at their mean. That is exactly
    :math:`\sum_{i<j} \tfrac12 (k_\theta/m) (\psi_i - \psi_j)^2`: one angle spring of
    :math:`k_\theta/m` between every pair of walls at the node (m = 2: a corner turns
    through two necks in series, :math:`k_\theta/2`; m = 3: three springs of
    :math:`k_\theta/3`). Returns the joint rows and their shares ``1/m``."""
    neighbours: dict[int, list[int]] = {}
    for w, (a, b) in enumerate(np.asarray(ring.bonds)):
        neighbours.setdefault(int(a), []).append(int(wall_nodes[w][1]))
        neighbours.setdefault(int(b), []).append(int(wall_nodes[w][-2]))
    rows, share = [], []
    for node in sorted(neighbours):
        ends = neighbours[node]
        m = len(ends)
        for i in range(m):
            for j in range(i + 1, m):
                rows.append((node, ends[i], ends[j]))
                share.append(1.0 / m)
    return rows, np.array(share)


def _neck_hinges(ring: Ring, wall_nodes) -> tuple[list, np.ndarray, list]:
    r"""The printed hinges at their place: every wall's second node (and second-to-last)
    is its neck, a distance d from the ring node (the neck's centre,
    :meth:`multiscale.geometry.Hinge.neck_centre`); the wall's first segment, node to
    neck, is a stub of the hub. The neck is one angle spring of :math:`k_	heta` at that
    node between the stub and the wall (the FEM's k_theta: the wall end clamped at the
    node, turned about the neck's centre, :func:`multiscale.fem.experiments.hinge_bend`,
    so its compliance is that of everything between node and neck). The hub with its m
    stubs is a rigid body that turns freely: an angle spring at the node between every
    pair of its stubs, each of :math:`E A d` (as stiff across as the stub is along:
    :data:`HUB_RIGIDITY` times :math:`12 E I d / t^2`, about 1700 :math:`k_	heta` on
    the default ring, so the hub gives way by less than 0.1 % of a neck's turn and
    sets no shorter time scale than the stubs' own axial springs).

    Returns the neck rows (shares 1) and the hub rows."""
    stubs: dict[int, list[int]] = {}
    rows = []
    for w, (a, b) in enumerate(np.asarray(ring.bonds)):
        chain = wall_nodes[w]
        rows.append((int(chain[1]), int(a), int(chain[2])))
        rows.append((int(chain[-2]), int(chain[-3]), int(b)))
        stubs.setdefault(int(a), []).append(int(chain[1]))
        stubs.setdefault(int(b), []).append(int(chain[-2]))
    hubs = [(node, ends[i], ends[j]) for node, ends in sorted(stubs.items())
            for i in range(len(ends)) for j in range(i + 1, len(ends))]
    return rows, np.ones(len(rows)), hubs


def _neighbour(ring: Ring, wall_nodes, node: int, other: int) -> int:
    """The node next to ``node`` on the wall from ``node`` to ring node ``other``."""
    for w, (a, b) in enumerate(np.asarray(ring.bonds)):
        if (a, b) == (node, other):
            return int(wall_nodes[w][1])
        if (a, b) == (other, node):
            return int(wall_nodes[w][-2])
    raise GeometryError(f"nodes {node} and {other} are not joined by a wall")


def _readonly(array):
    array = np.asarray(array)
    array.flags.writeable = False
    return array
