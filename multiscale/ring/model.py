r"""The whole ring in the DEM: walls as beams, flexure hinges, disks (DESIGN.md section 3).

A :class:`RingModel` binds a :class:`multiscale.geometry.Ring`, the disks that
fill its cells (:class:`multiscale.ring.fill.Fill`), the stiffnesses
(:class:`multiscale.ring.stiffness.Stiffness`) and how the ring is built
(:class:`multiscale.ring.structure.AsBuilt`):

- every wall is a beam of segments (:class:`multiscale.ring.structure.WallStructure`):
  axial springs :math:`k_s = 1/(\ell_s/(E_w t h) + n_s c_{neck})` (the hinge necks at
  the wall's ends in series) and angle springs :math:`E_w I/\bar\ell` between
  segments; walls touch each other (:mod:`multiscale.ring._wall_contact`);
- every cell corner carries a rotational spring :math:`k_\theta` on its angle, the
  printed flexure hinge (:math:`k_\theta = 0` are the paper's free hinges);
- the stress-free geometry is the as-built one (a seeded imperfection of the nodes,
  rest lengths and angles follow it) and disks are printed smaller by a clearance;
- disks interact with the disks and walls of their own cell only, through the
  linear springs :math:`U = \tfrac{\epsilon}{2}(1 - r/\sigma)^2` with
  :math:`\epsilon = k_{pp}\sigma^2` per disk pair (so the force is
  :math:`k_{pp}` times the overlap whatever the radii) and
  :math:`\epsilon = k_{pb} R^2` per disk-wall pair; walls have the ring's
  thickness ``t`` (the disk sees the face at ``t/2`` from the centre-line).

The state is one array ``x`` (n_nodes + n_disks, 2), mm: the wall nodes (the ring's
nodes in :attr:`multiscale.geometry.Ring.nodes` numbering, then the beams' interior
nodes) then the disk centres. :meth:`AsBuilt.ideal` gives the model of hinged bars
on the perfect ring (one axial bond per wall, no bending, no wall contact).
Loads (:mod:`multiscale.ring.loads`) enter the energy as potentials;
:meth:`RingModel.relax` (:mod:`multiscale.ring.relax`) minimises with a compiled
FIRE 2.0 loop, :meth:`RingModel.check` and :meth:`RingModel.stiffness_matrix`
(:mod:`multiscale.ring.checks`) find states that cannot exist and the Hessian.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from multiscale.calibration import check_applies
from multiscale.errors import ParameterError
from multiscale.geometry import Ring
from multiscale.geometry.polygon import polygon_area
from multiscale.ring import _friction
from multiscale.ring import _kernels as kern
from multiscale.ring._wall_contact import live_disk_walls, merged_wall_overlaps, wall_pairs
from multiscale.ring.checks import check_state, stale_lists_error, stiffness_matrix
from multiscale.ring.fill import Fill, fill_disks, packing_on_cell
from multiscale.ring.friction import Friction, FrictionState, weights_n
from multiscale.ring.loads import NO_LOAD, KernelLoad
from multiscale.ring.relax import FORCE_TOLERANCE_N, Relaxation, relax
from multiscale.ring.stiffness import Stiffness
from multiscale.ring.structure import AsBuilt, WallStructure

__all__ = ["PART_NAMES", "RingModel"]
# also importable from here, as before the ring package was split: the names other code
# imports from this module
__all__ += ["AsBuilt", "FORCE_TOLERANCE_N", "Fill", "KernelLoad", "Relaxation", "Stiffness",
            "packing_on_cell"]

#: Names of the energy parts, in the order of :attr:`Relaxation.parts`.
PART_NAMES = ("bond", "hinge", "bending", "contact", "wall_contact", "friction", "pressure",
              "cord", "shear")
#: Verlet skin of the contact lists, mm: wall-wall candidates within ``t + skin``, disk-wall
#: pairs within ``R + skin`` of touching; listed again when a wall node or a disk has moved
#: by more than half of it.
WALL_SKIN_MM = 2.0


# ----------------------------------------------------------------------- model
@dataclass(frozen=True, eq=False)
class WallContacts:
    """The Verlet lists of the walls' contacts: wall-wall candidates ((node, segment)
    pairs), the disk-wall pairs within the skin (indices into
    :attr:`RingModel.candidate_pairs`' second array), and the wall nodes' and disks'
    positions when they were made."""

    pairs: np.ndarray
    disk_walls: np.ndarray
    reference: np.ndarray


@dataclass(frozen=True, eq=False)
class RingModel:
    """A ring with its disks and stiffnesses, as built; make with :meth:`build`.

    Attributes
    ----------
    ring : Ring
    stiffness : Stiffness
    radii_mm : (D,) array
        The disks' radii as printed (the fill's minus half the clearance).
    disk_cells : (D,) int array
        The cell of each disk.
    disk_positions_mm : (D, 2) array
        Initial disk centres.
    fill : Fill
    cell_seeds : tuple of int
        The seed of each cell for random fills (empty otherwise).
    as_built : AsBuilt
    structure : WallStructure
        The walls as beams in their stress-free (as-built) state.
    friction : Friction
        Coulomb friction of the contacts and the substrate (:mod:`multiscale.ring.friction`);
        with it the state has rows for the disks' arc coordinates after the disk centres.
    """

    ring: Ring
    stiffness: Stiffness
    radii_mm: np.ndarray = field(repr=False)
    disk_cells: np.ndarray = field(repr=False)
    disk_positions_mm: np.ndarray = field(repr=False)
    fill: Fill
    cell_seeds: tuple = field(repr=False)
    as_built: AsBuilt
    structure: WallStructure = field(repr=False)
    friction: Friction = field(default_factory=Friction.none)

    @classmethod
    def build(cls, ring: Ring | None = None, fill: Fill | str = "empty",
              stiffness=None, seed: int = 0, as_built: AsBuilt | None = None,
              friction: Friction | None = None) -> RingModel:
        """The model of ``ring`` filled by ``fill`` (a :class:`Fill` or its short form).

        ``stiffness``: a :class:`Stiffness`, or a choice with a ``resolve(ring,
        disk_diameters_mm)`` method (:class:`multiscale.ring.calibrated.StiffnessChoice`,
        resolved for the disks as printed); default: the FEM calibration of the ring's
        own parts. ``seed`` seeds random fills; ``as_built`` (default :class:`AsBuilt`)
        the beams, the imperfection (its own seed) and the clearance; ``friction``
        (default :meth:`Friction.none`, the frictionless model; the studies and the CLI
        default to :class:`Friction`, mu = 0.4 and the sheet's drag).
        """
        ring = Ring() if ring is None else ring
        if isinstance(fill, str):
            fill = Fill.parse(fill, seed=seed)
        as_built = AsBuilt() if as_built is None else as_built
        disks = fill_disks(ring, fill)
        radii = np.asarray(disks.radii_mm, dtype=float) - 0.5 * as_built.disk_clearance_mm
        if len(radii) and radii.min() <= 0.0:
            raise ParameterError(
                f"disk_clearance_mm = {as_built.disk_clearance_mm:g} mm is not smaller than the "
                f"smallest disk ({2 * disks.radii_mm.min():.3g} mm); use a smaller clearance")
        stiffness = _default_stiffness() if stiffness is None else stiffness
        if not isinstance(stiffness, Stiffness):
            stiffness = stiffness.resolve(ring, 2.0 * radii)
        check_applies(stiffness.calibration, ring, 2.0 * radii,  # the disks as printed
                      allow_mismatch=stiffness.allow_mismatch)
        structure = WallStructure.build(ring, as_built.segment_length_mm, as_built.imperfection,
                                        hubs=as_built.hinge_hubs, necks=as_built.printed_necks)
        friction = Friction.none() if friction is None else friction
        return cls(ring, stiffness, radii, disks.cells, disks.positions_mm, fill,
                   disks.cell_seeds, as_built, structure, friction)

    # ------------------------------------------------------------- counts
    @property
    def n_nodes(self) -> int:
        """Wall nodes: the ring's and the beams' interior nodes."""
        return self.structure.n_nodes

    @property
    def n_disks(self) -> int:
        return len(self.radii_mm)

    @property
    def rotation_row(self) -> int:
        """First row of the disks' arc coordinates ``R phi`` (two disks a row; -1: the
        disks do not turn, the state has no such rows)."""
        return self.n_nodes + self.n_disks if self.friction.turning and self.n_disks else -1

    @property
    def n_rows(self) -> int:
        """Rows of a state: wall nodes, disk centres, then the arc coordinates (if any)."""
        turning = self.rotation_row >= 0
        return self.n_nodes + self.n_disks + (self.n_disks + 1) // 2 * turning

    @property
    def height_mm(self) -> float:
        return self.ring.height

    @property
    def bonds(self) -> np.ndarray:
        """The wall segments, (S, 2) node indices."""
        return self.structure.bonds

    @property
    def cavity_nodes(self) -> np.ndarray:
        """The inner wall's nodes, counter-clockwise: the cavity's boundary."""
        return self.structure.cavity_loop

    @property
    def outer_nodes(self) -> np.ndarray:
        """The outer wall's nodes, counter-clockwise."""
        return self.structure.outer_loop

    def initial_state(self) -> np.ndarray:
        """The stress-free (as-built) nodes and the disks of the fill, unturned, (rows, 2)."""
        turns = np.zeros((self.n_rows - self.n_nodes - self.n_disks, 2))
        return np.vstack([self.structure.rest_nodes_mm, self.disk_positions_mm.reshape(-1, 2),
                          turns])

    def disk_turns(self, x) -> np.ndarray:
        """The disks' rotations at ``x``, rad (zeros when they do not turn), (D,)."""
        if self.rotation_row < 0:
            return np.zeros(self.n_disks)
        arcs = np.asarray(x, dtype=float).reshape(-1, 2)[self.rotation_row:].reshape(-1)
        return arcs[: self.n_disks] / self.radii_mm

    # --------------------------------------------------------- kernel arrays
    @cached_property
    def _arrays(self) -> dict:
        ring, st, walls = self.ring, self.stiffness, self.structure
        bonds = np.ascontiguousarray(walls.bonds, dtype=np.int64)
        rest = np.ascontiguousarray(walls.rest_lengths_mm, dtype=float)
        necks = np.sum(bonds < ring.n_nodes, axis=1)
        joints = np.ascontiguousarray(walls.joints, dtype=np.int64)
        ei = st.bending_rigidity_nmm2(ring.wall_thickness, ring.height)
        k_joint = walls.joint_stiffness(st.k_theta_nmm_per_rad, ei)
        pp, pw = [], []
        for k in range(ring.n_cells):
            disks = np.flatnonzero(self.disk_cells == k)
            j, i = np.triu_indices(len(disks), 1)
            pp.append(np.stack([disks[j], disks[i]], axis=1))
            segments = np.concatenate([walls.segments_of_wall(w) for w in ring.cell_bonds[k]])
            d, w = np.meshgrid(disks, segments, indexing="ij")
            pw.append(np.stack([d.ravel(), w.ravel()], axis=1))
        pp = np.ascontiguousarray(np.vstack(pp) if pp else np.zeros((0, 2)), dtype=np.int64)
        pw = np.ascontiguousarray(np.vstack(pw) if pw else np.zeros((0, 2)), dtype=np.int64)
        r = self.radii_mm
        sigma = r[pp[:, 0]] + r[pp[:, 1]] if len(pp) else np.zeros(0)
        eps_pp = st.k_pp_n_per_mm * sigma**st.alpha
        eps_pw = st.k_pb_n_per_mm * r[pw[:, 0]] ** st.disk_wall_alpha if len(pw) else np.zeros(0)
        # a disk's contacts with the segments of one wall are one contact
        key = pw[:, 0] * ring.n_bonds + walls.segment_wall[pw[:, 1]]
        pw_group = np.unique(key, return_inverse=True)[1].astype(np.int64).reshape(-1)
        loops = [np.asarray(loop, dtype=np.int64) for loop in walls.cell_loops]
        if len({len(loop) for loop in loops}) != 1:
            raise ParameterError("the cells' walls have different numbers of segments; use a "
                                 "segment length that splits every cell alike")
        return dict(bonds=bonds, rest=rest, k_bond=st.bond_stiffness(rest, necks),
                    joints=joints, theta0=np.ascontiguousarray(walls.rest_angles),
                    k_joint=np.ascontiguousarray(k_joint), pp=pp,
                    eps_pp=np.ascontiguousarray(eps_pp), pw=pw,
                    eps_pw=np.ascontiguousarray(eps_pw), pw_group=pw_group,
                    n_groups=int(pw_group.max()) + 1 if len(pw_group) else 0,
                    loops=np.array(loops),
                    outer=np.ascontiguousarray(walls.outer_loop, dtype=np.int64),
                    radii=np.ascontiguousarray(r, dtype=float))

    @property
    def candidate_pairs(self) -> tuple[np.ndarray, np.ndarray]:
        """Candidate (disk, disk) and (disk, segment) pairs: only within each cell."""
        return self._arrays["pp"], self._arrays["pw"]

    def wall_contacts(self, x) -> WallContacts:
        """The contact lists at ``x`` (no wall-wall pairs where walls do not touch in this
        model)."""
        x = np.ascontiguousarray(np.asarray(x, dtype=float).reshape(-1, 2))
        a = self._arrays
        live = live_disk_walls(x, self.n_nodes, a["bonds"], a["pw"], a["radii"],
                               0.5 * self.ring.wall_thickness, WALL_SKIN_MM)
        reference = x[: self.n_nodes + self.n_disks].copy()
        if not self.as_built.wall_contact:
            return WallContacts(np.zeros((0, 2), dtype=np.int64), live, reference)
        offsets, neighbours = self.structure.node_neighbours
        pairs = wall_pairs(reference[: self.n_nodes], a["bonds"], offsets, neighbours,
                           self.ring.wall_thickness + WALL_SKIN_MM)
        return WallContacts(np.ascontiguousarray(pairs, dtype=np.int64), live, reference)

    @cached_property
    def _substrate(self) -> tuple[np.ndarray, np.ndarray]:
        """``(cap, stiffness)`` (rows, 2) of the substrate's stick springs (N, N/mm)."""
        fr = self.friction
        cap = np.zeros((self.n_rows, 2))
        if fr.substrate_mu > 0.0:
            nodes, disks = weights_n(self, fr.infill)
            cap[: self.n_nodes] = fr.substrate_mu * nodes[:, None]
            cap[self.n_nodes: self.n_nodes + self.n_disks] = fr.substrate_mu * disks[:, None]
            if self.rotation_row >= 0:
                # a disk's face dragged round: torque 2/3 mu W R, over R per arc length
                flat = np.zeros(2 * (self.n_rows - self.rotation_row))
                flat[: self.n_disks] = 2.0 / 3.0 * fr.substrate_mu * disks
                cap[self.rotation_row:] = flat.reshape(-1, 2)
        return cap, cap / fr.stick_mm

    def system_arrays(self, history: FrictionState | None) -> dict:
        """The friction's fields of :class:`kern.RingSystem` from ``history`` (None:
        frictionless, or no history yet: every spring unstretched at its start)."""
        fr = self.friction
        if not fr.active:
            empty = np.zeros((0, 2))
            return dict(rot0=-1, mu_pp=0.0, mu_pw=0.0, kappa=0.0, x0=empty, ut_pp=np.zeros(0),
                        ut_pw=np.zeros(0), sub_cap=empty, sub_k=empty, anchor=empty,
                        start_pp=empty, start_pw=empty)
        if history is None:
            raise ParameterError("a model with friction needs the friction's history: "
                                 "FrictionState.fresh(model, x) for a ring just assembled")
        if history.x.shape != (self.n_rows, 2):
            raise ParameterError(f"friction history of a state of {history.x.shape[0]} rows for "
                                 f"a model of {self.n_rows}; it belongs to another model")
        cap, k = self._substrate
        a, st = self._arrays, self.stiffness
        start_pp, start_pw = _friction.contact_start(
            history.x, self.n_nodes, a["radii"], 0.5 * self.ring.wall_thickness, a["bonds"],
            a["pp"], a["eps_pp"], float(st.alpha), a["pw"], a["eps_pw"],
            float(st.disk_wall_alpha), fr.kappa, a["pw_group"], a["n_groups"])
        return dict(rot0=self.rotation_row, mu_pp=fr.mu_pp, mu_pw=fr.mu_pw, kappa=fr.kappa,
                    x0=history.x, ut_pp=history.ut_pp, ut_pw=history.ut_pw,
                    sub_cap=cap, sub_k=k, anchor=history.anchor, start_pp=start_pp,
                    start_pw=start_pw)

    def friction_history(self, x, history: FrictionState | None = None
                         ) -> FrictionState | None:
        """``history``, or for a model with friction and none given the history of a ring
        just assembled at ``x`` (every spring unstretched); None without friction."""
        if history is None and self.friction.active:
            return FrictionState.fresh(self, x)
        return history

    def system(self, load: KernelLoad, contacts: WallContacts,
               history: FrictionState | None = None) -> kern.RingSystem:
        """The compiled kernels' record of this model under ``load`` (and, with friction,
        the history of the step's start)."""
        a = self._arrays
        fr = self.system_arrays(history)
        free = np.ones(self.n_rows)
        free[np.asarray(load.fixed, dtype=np.int64)] = 0.0
        st = self.stiffness
        return kern.RingSystem(
            self.n_nodes, a["bonds"], a["rest"], a["k_bond"], a["joints"], a["theta0"],
            a["k_joint"], self.structure.n_hinges, a["radii"], 0.5 * self.ring.wall_thickness,
            a["pp"], a["eps_pp"], float(st.alpha), a["pw"], contacts.disk_walls, a["eps_pw"],
            float(st.disk_wall_alpha), contacts.pairs, float(st.k_ww_n_per_mm),
            float(self.ring.wall_thickness), contacts.reference, (0.5 * WALL_SKIN_MM) ** 2,
            a["outer"],
            float(load.p_h), float(load.tension),
            np.ascontiguousarray(load.nodes, dtype=np.int64),
            np.ascontiguousarray(load.forces, dtype=float).reshape(-1, 2),
            np.ascontiguousarray(load.reference, dtype=float).reshape(-1, 2),
            np.ascontiguousarray(load.slide_nodes, dtype=np.int64),
            np.ascontiguousarray(load.slide_dirs, dtype=float).reshape(-1, 2), free,
            np.zeros(kern.PARTS_BUFFER), int(fr["rot0"]), float(fr["mu_pp"]),
            float(fr["mu_pw"]), float(fr["kappa"]), fr["x0"], fr["ut_pp"], fr["ut_pw"],
            fr["sub_cap"], fr["sub_k"], fr["anchor"], fr["start_pp"], fr["start_pw"],
            np.arange(len(a["outer"]), dtype=np.int64), a["pw_group"], a["n_groups"])

    # ------------------------------------------------------------ energies
    def energy_and_forces(self, x, load: KernelLoad = NO_LOAD,
                          contacts: WallContacts | None = None,
                          history: FrictionState | None = None):
        """``(energy, parts, forces)`` at ``x``; forces (rows, 2) are minus the gradient
        (friction's are its law's: see :mod:`multiscale.ring._friction`).

        Rows of fixed nodes get zero force, and grips no force along their direction.
        ``contacts``: the wall-contact list to use (default: listed at ``x``);
        ``history``: the friction's at the step's start (default: none, at ``x``).
        """
        x = np.ascontiguousarray(x, dtype=float).reshape(-1, 2)
        contacts = self.wall_contacts(x) if contacts is None else contacts
        history = self.friction_history(x, history)
        f = np.zeros_like(x)
        system = self.system(load, contacts, history)
        u = kern.ring_energy_forces(x, f, *system)
        if system.parts[kern.REBUILD]:
            raise stale_lists_error()
        return float(u), system.parts[: kern.N_PARTS].copy(), f

    # ------------------------------------------- relaxation, checks, Hessian
    # functions of (model, x, ...) in their own modules, bound here as methods:
    #: :func:`multiscale.ring.relax.relax`: FIRE-minimise from ``x`` under a load.
    relax = relax
    #: :func:`multiscale.ring.checks.check_state`: raise for a state that cannot exist.
    check = check_state
    #: :func:`multiscale.ring.checks.stiffness_matrix`: the finite-difference Hessian.
    stiffness_matrix = stiffness_matrix

    def stiffest_rate(self) -> float:
        """Gershgorin bound on the largest curvature per unit mass, N/mm (FIRE's time scale)."""
        a = self._arrays
        k = np.zeros(self.n_rows)
        np.add.at(k, a["bonds"][:, 0], 2.0 * a["k_bond"])
        np.add.at(k, a["bonds"][:, 1], 2.0 * a["k_bond"])
        if len(a["joints"]) and self.as_built.beams:
            # an angle spring k between segments of length l: |grad theta| <= 2/l per node
            shortest = float(a["rest"].min())
            per_joint = 8.0 * a["k_joint"] / shortest**2
            for col in range(3):
                np.add.at(k, a["joints"][:, col], per_joint)
        if self.as_built.wall_contact:
            k[: self.n_nodes] += 2.0 * 2 * self.stiffness.k_ww_n_per_mm
        if self.n_disks:
            # a tangential spring k_t couples a disk's centre, its arc and the other body's
            # centre and arc: at most 1 + 2 kappa times a contact's normal term per row
            grow = 1.0 + 2.0 * self.friction.kappa if self.friction.contacts else 1.0
            per_disk = 2.0 * (6 * self.stiffness.k_pp_n_per_mm + 3 * self.stiffness.k_pb_n_per_mm)
            k[self.n_nodes:] += grow * per_disk
            k[: self.n_nodes] += grow * 2.0 * 3 * self.stiffness.k_pb_n_per_mm
        if self.friction.substrate_mu > 0.0:
            k += self._substrate[1].max(axis=1)
        return float(k.max())

    # ------------------------------------------------------------- measures
    def bond_forces(self, x) -> np.ndarray:
        """Axial force of every wall segment at ``x``, ``k_s (l_s - l_s^0)``, N (tension > 0).

        Returns
        -------
        (n_segments,) array
        """
        x = np.asarray(x, dtype=float).reshape(-1, 2)
        a = self._arrays
        d = x[a["bonds"][:, 1]] - x[a["bonds"][:, 0]]
        return a["k_bond"] * (np.hypot(d[:, 0], d[:, 1]) - a["rest"])

    def nodes_of(self, x) -> np.ndarray:
        return np.asarray(x)[: self.n_nodes]

    def disks_of(self, x) -> np.ndarray:
        return np.asarray(x)[self.n_nodes: self.n_nodes + self.n_disks]

    def cavity_of(self, x) -> np.ndarray:
        """The cavity's boundary points at ``x`` (the inner wall's nodes), (C, 2)."""
        return np.asarray(x)[..., self.cavity_nodes, :]

    def cavity_area(self, x) -> float:
        """Area inside the inner wall's centre-line, mm2."""
        return abs(polygon_area(self.cavity_of(x)))

    def outer_area(self, x) -> float:
        """Area inside the outer wall's centre-line, mm2."""
        return polygon_area(np.asarray(x)[self.outer_nodes])

    def cord(self, x, tolerance_mm: float = 1e-6) -> tuple[float, float]:
        """``(length, f)``: the cord's length (hull perimeter, mm) and the fraction f of the
        outer wall's length that it touches.

        An outer wall element (a ring wall between two of the ring's nodes) touches the
        cord when both its ends lie on the hull's boundary (within ``tolerance_mm``): the
        cord spans it even where the element bows inward under it by a fraction of a
        millimetre (the paper measures f from photographs). With one segment per wall
        this is the hull's edges between consecutive outer nodes.
        """
        x = np.asarray(x, dtype=float)
        outer = np.ascontiguousarray(x[self.outer_nodes])
        hull = kern.convex_hull(outer)
        loop = outer[hull]
        edges = np.roll(loop, -1, axis=0) - loop
        lengths = np.linalg.norm(edges, axis=1)
        corners = np.asarray(self.ring.bonds)[self._outer_walls]
        ends = x[corners.reshape(-1)]
        rel = ends[:, None, :] - loop[None, :, :]
        s = np.clip(np.sum(rel * edges[None], axis=2) / np.maximum(lengths**2, 1e-300),
                    0.0, 1.0)
        gap = np.linalg.norm(rel - s[..., None] * edges[None], axis=2).min(axis=1)
        on = np.all((gap <= tolerance_mm).reshape(-1, 2), axis=1)
        walls = np.linalg.norm(x[corners[:, 1]] - x[corners[:, 0]], axis=1)
        return float(lengths.sum()), min(1.0, float(walls[on].sum() / walls.sum()))

    @cached_property
    def _outer_walls(self) -> np.ndarray:
        """The ring walls (:attr:`Ring.bonds` indices) of the outer wall."""
        n = self.ring.n_cells
        return np.array([w for w, (a, b) in enumerate(np.asarray(self.ring.bonds))
                         if a >= n and b >= n], dtype=np.int64)

    def contacts(self, x, threshold_n: float = 0.0) -> dict:
        """The contacts at ``x`` with force above ``threshold_n``.

        Returns a dict of arrays: ``pp`` (C, 2) disk pairs, ``pp_force`` (C,) N,
        ``pw`` (Q, 2) (disk, segment), ``pw_wall`` (Q,) the ring wall of that segment
        (:attr:`Ring.bonds` index), ``pw_force`` (Q,) N, ``pw_point`` (Q, 2) the contact
        point on the wall's face.
        """
        x = np.asarray(x, dtype=float).reshape(-1, 2)
        a = self._arrays
        disks = x[self.n_nodes: self.n_nodes + self.n_disks]
        r = a["radii"]
        pp, pw = a["pp"], a["pw"]
        st = self.stiffness
        out = {}
        if len(pp):
            d = disks[pp[:, 0]] - disks[pp[:, 1]]
            dist = np.hypot(d[:, 0], d[:, 1])
            sigma = r[pp[:, 0]] + r[pp[:, 1]]
            xi = np.clip(1.0 - dist / sigma, 0.0, None)
            force = a["eps_pp"] / sigma * xi ** (st.alpha - 1.0)
            on = (xi > 0) & (force > threshold_n)
            out["pp"], out["pp_force"] = pp[on], force[on]
        else:
            out["pp"], out["pp_force"] = np.zeros((0, 2), dtype=np.int64), np.zeros(0)
        if len(pw):
            p = disks[pw[:, 0]]
            ends_a = x[a["bonds"][pw[:, 1], 0]]
            ends_b = x[a["bonds"][pw[:, 1], 1]]
            e = ends_b - ends_a
            s = np.clip(np.sum((p - ends_a) * e, axis=1) / np.sum(e * e, axis=1), 0.0, 1.0)
            c = ends_a + s[:, None] * e
            d = p - c
            dist = np.hypot(d[:, 0], d[:, 1])
            rr = r[pw[:, 0]]
            # a disk's contacts with one wall merged, each pair with its share
            xi, share, _carrier = merged_wall_overlaps(
                np.ascontiguousarray(x), self.n_nodes, r, 0.5 * self.ring.wall_thickness,
                a["bonds"], pw, np.arange(len(pw), dtype=np.int64), a["pw_group"],
                a["n_groups"])
            force = a["eps_pw"] / rr * xi ** (st.disk_wall_alpha - 1.0) * share
            on = (xi > 0) & (force > threshold_n)
            normal = d / np.where(dist > 0, dist, 1.0)[:, None]
            out["pw"], out["pw_force"] = pw[on], force[on]
            out["pw_wall"] = self.structure.segment_wall[pw[on, 1]]
            out["pw_point"] = (c + 0.5 * self.ring.wall_thickness * normal)[on]
        else:
            out["pw"], out["pw_force"] = np.zeros((0, 2), dtype=np.int64), np.zeros(0)
            out["pw_wall"] = np.zeros(0, dtype=np.int64)
            out["pw_point"] = np.zeros((0, 2))
        return out

    def touching_walls(self, x) -> int:
        """Number of (node, segment) pairs of walls in contact at ``x``."""
        if not self.as_built.wall_contact:
            return 0
        x = np.ascontiguousarray(np.asarray(x, dtype=float).reshape(-1, 2)[: self.n_nodes])
        offsets, neighbours = self.structure.node_neighbours
        # the candidates closer than the wall thickness are the pairs in contact
        return len(wall_pairs(x, self._arrays["bonds"], offsets, neighbours,
                              self.ring.wall_thickness))

    def describe(self) -> dict:
        """Plain data describing the model (for records)."""
        return {"ring": self.ring.parameters(), "fill": self.fill.to_dict(),
                "stiffness": self.stiffness.to_dict(), "as_built": self.as_built.to_dict(),
                **({"friction": self.friction.to_dict()} if self.friction.active else {}),
                "n_disks": self.n_disks, "n_wall_nodes": self.n_nodes,
                "n_segments": int(self.structure.n_segments),
                "cell_seeds": list(self.cell_seeds),
                "packing_fraction": self.packing_fraction,
                "printed_packing_fraction": self.printed_packing_fraction}

    @property
    def packing_fraction(self) -> float:
        """Mean packing fraction of the cells as designed (the fill's disks over the free
        area: the paper's phi)."""
        return self._fraction(self.radii_mm + 0.5 * self.as_built.disk_clearance_mm)

    @property
    def printed_packing_fraction(self) -> float:
        """The same for the disks as printed (smaller by the clearance)."""
        return self._fraction(self.radii_mm)

    def _fraction(self, radii) -> float:
        if not self.n_disks:
            return 0.0
        return float(np.pi * np.sum(radii**2) / (self.ring.n_cells * self.ring.cell_free_area))


def _default_stiffness():
    """The default stiffnesses: the FEM calibration of the ring's own parts (a choice,
    resolved in :meth:`RingModel.build` once the disks are known)."""
    from multiscale.ring.calibrated import StiffnessChoice

    return StiffnessChoice()
