r"""The whole ring in the DEM: wall bonds, corner hinges, disks (DESIGN.md section 3).

A :class:`RingModel` binds a :class:`multiscale.geometry.Ring`, the disks that
fill its cells (:class:`multiscale.ring.fill.Fill`) and the stiffnesses
(:class:`multiscale.ring.stiffness.Stiffness`):

- every wall is an axial spring :math:`k_b = E A / L^0_b` between its nodes;
- every cell corner carries a rotational spring :math:`k_\theta` on its angle
  (:math:`k_\theta = 0` are the paper's free hinges);
- disks interact with the disks and walls of their own cell only, through the
  linear springs :math:`U = \tfrac{\epsilon}{2}(1 - r/\sigma)^2` with
  :math:`\epsilon = k_{pp}\sigma^2` per disk pair (so the force is
  :math:`k_{pp}` times the overlap whatever the radii) and
  :math:`\epsilon = k_{pb} R^2` per disk-wall pair; walls have the ring's
  thickness ``t`` (the disk sees the face at ``t/2`` from the centre-line).

The state is one array ``x`` (n_nodes + n_disks, 2), mm: the wall nodes
(:attr:`multiscale.geometry.Ring.nodes` numbering) then the disk centres.
Loads (:mod:`multiscale.ring.loads`) enter the energy as potentials;
:meth:`RingModel.relax` (:mod:`multiscale.ring.relax`) minimises with a compiled
FIRE 2.0 loop, :meth:`RingModel.check` and :meth:`RingModel.stiffness_matrix`
(:mod:`multiscale.ring.checks`) find states that cannot exist and the Hessian.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from multiscale.calibration import check_applies
from multiscale.geometry import Ring
from multiscale.geometry.polygon import polygon_area
from multiscale.ring import _kernels as kern
from multiscale.ring.checks import check_state, stiffness_matrix
from multiscale.ring.fill import Fill, fill_disks, packing_on_cell
from multiscale.ring.loads import NO_LOAD, KernelLoad
from multiscale.ring.relax import FORCE_TOLERANCE_N, Relaxation, relax
from multiscale.ring.stiffness import Stiffness

__all__ = ["PART_NAMES", "RingModel"]
# also importable from here, as before the ring package was split: the names other code
# imports from this module
__all__ += ["FORCE_TOLERANCE_N", "Fill", "KernelLoad", "Relaxation", "Stiffness",
            "packing_on_cell"]

#: Names of the energy parts, in the order of :attr:`Relaxation.parts`.
PART_NAMES = ("bond", "hinge", "contact", "pressure", "cord", "shear")


# ----------------------------------------------------------------------- model
@dataclass(frozen=True, eq=False)
class RingModel:
    """A ring with its disks and stiffnesses; build with :meth:`build`.

    Attributes
    ----------
    ring : Ring
    stiffness : Stiffness
    radii_mm : (D,) array
    disk_cells : (D,) int array
        The cell of each disk.
    disk_positions_mm : (D, 2) array
        Initial disk centres.
    fill : Fill
    cell_seeds : tuple of int
        The seed of each cell for random fills (empty otherwise).
    """

    ring: Ring
    stiffness: Stiffness
    radii_mm: np.ndarray
    disk_cells: np.ndarray
    disk_positions_mm: np.ndarray
    fill: Fill = Fill("empty")
    cell_seeds: tuple = ()

    @classmethod
    def build(cls, ring: Ring | None = None, fill: Fill | str = "empty",
              stiffness: Stiffness | None = None, seed: int = 0) -> RingModel:
        """The model of ``ring`` filled by ``fill`` (a :class:`Fill` or its short form)."""
        ring = Ring() if ring is None else ring
        if isinstance(fill, str):
            fill = Fill.parse(fill, seed=seed)
        stiffness = Stiffness.default() if stiffness is None else stiffness
        disks = fill_disks(ring, fill)
        check_applies(stiffness.calibration, ring, 2.0 * disks.radii_mm,
                      allow_mismatch=stiffness.allow_mismatch)
        return cls(ring, stiffness, disks.radii_mm, disks.cells, disks.positions_mm, fill,
                   disks.cell_seeds)

    # ------------------------------------------------------------- counts
    @property
    def n_nodes(self) -> int:
        return self.ring.n_nodes

    @property
    def n_disks(self) -> int:
        return len(self.radii_mm)

    @property
    def height_mm(self) -> float:
        return self.ring.height

    def initial_state(self) -> np.ndarray:
        """Nodes at the ring's design positions and the disks of the fill, (N + D, 2)."""
        return np.vstack([self.ring.nodes, self.disk_positions_mm.reshape(-1, 2)])

    # --------------------------------------------------------- kernel arrays
    @cached_property
    def _arrays(self) -> dict:
        ring, st = self.ring, self.stiffness
        bonds = np.ascontiguousarray(ring.bonds, dtype=np.int64)
        rest = np.ascontiguousarray(ring.bond_lengths, dtype=float)
        joints = np.ascontiguousarray(ring.joints[:, 1:4], dtype=np.int64)
        x0 = ring.nodes
        a = x0[joints[:, 1]] - x0[joints[:, 0]]
        b = x0[joints[:, 2]] - x0[joints[:, 0]]
        theta0 = np.arctan2(a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0], np.sum(a * b, axis=1))
        pp, pw = [], []
        for k in range(ring.n_cells):
            disks = np.flatnonzero(self.disk_cells == k)
            j, i = np.triu_indices(len(disks), 1)
            pp.append(np.stack([disks[j], disks[i]], axis=1))
            walls = np.array(ring.cell_bonds[k], dtype=np.int64)
            d, w = np.meshgrid(disks, walls, indexing="ij")
            pw.append(np.stack([d.ravel(), w.ravel()], axis=1))
        pp = np.ascontiguousarray(np.vstack(pp) if pp else np.zeros((0, 2)), dtype=np.int64)
        pw = np.ascontiguousarray(np.vstack(pw) if pw else np.zeros((0, 2)), dtype=np.int64)
        r = self.radii_mm
        sigma = r[pp[:, 0]] + r[pp[:, 1]] if len(pp) else np.zeros(0)
        eps_pp = st.k_pp_n_per_mm * sigma**2
        eps_pw = st.k_pb_n_per_mm * r[pw[:, 0]] ** 2 if len(pw) else np.zeros(0)
        loops = np.array(ring.cell_nodes, dtype=np.int64)
        outer = np.arange(ring.n_cells, ring.n_nodes, dtype=np.int64)
        return dict(bonds=bonds, rest=rest, k_bond=st.bond_stiffness(rest), joints=joints,
                    theta0=theta0, pp=pp, eps_pp=np.ascontiguousarray(eps_pp),
                    pw=pw, eps_pw=np.ascontiguousarray(eps_pw), loops=loops, outer=outer,
                    radii=np.ascontiguousarray(r, dtype=float))

    @property
    def candidate_pairs(self) -> tuple[np.ndarray, np.ndarray]:
        """Candidate (disk, disk) and (disk, bond) pairs: only within each cell."""
        return self._arrays["pp"], self._arrays["pw"]

    def _args(self, load: KernelLoad):
        a = self._arrays
        free = np.ones(self.n_nodes + self.n_disks)
        free[np.asarray(load.fixed, dtype=np.int64)] = 0.0
        return (self.n_nodes, a["bonds"], a["rest"], a["k_bond"], a["joints"], a["theta0"],
                float(self.stiffness.k_theta_nmm_per_rad), a["radii"],
                0.5 * self.ring.wall_thickness, a["pp"], a["eps_pp"], a["pw"], a["eps_pw"],
                float(self.stiffness.alpha), a["outer"], float(load.p_h), float(load.tension),
                np.ascontiguousarray(load.nodes, dtype=np.int64),
                np.ascontiguousarray(load.forces, dtype=float).reshape(-1, 2),
                np.ascontiguousarray(load.reference, dtype=float).reshape(-1, 2), free)

    # ------------------------------------------------------------ energies
    def energy_and_forces(self, x, load: KernelLoad = NO_LOAD):
        """``(energy, parts, forces)`` at ``x``; forces (N + D, 2) are minus the gradient.

        Rows of fixed nodes get zero force.
        """
        x = np.ascontiguousarray(x, dtype=float).reshape(-1, 2)
        f = np.zeros_like(x)
        parts = np.zeros(kern.N_PARTS)
        u = kern.ring_energy_forces(x, f, *self._args(load), parts)
        return float(u), parts, f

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
        k = np.zeros(self.n_nodes + self.n_disks)
        np.add.at(k, a["bonds"][:, 0], 2.0 * a["k_bond"])
        np.add.at(k, a["bonds"][:, 1], 2.0 * a["k_bond"])
        if self.n_disks:
            per_disk = 2.0 * (6 * self.stiffness.k_pp_n_per_mm + 3 * self.stiffness.k_pb_n_per_mm)
            k[self.n_nodes:] += per_disk
            k[: self.n_nodes] += 2.0 * 3 * self.stiffness.k_pb_n_per_mm
        return float(k.max())

    # ------------------------------------------------------------- measures
    def bond_forces(self, x) -> np.ndarray:
        """Axial force of every wall bond at ``x``, ``k_b (L_b - L_b^0)``, N (tension > 0).

        Returns
        -------
        (n_bonds,) array
        """
        x = np.asarray(x, dtype=float).reshape(-1, 2)
        a = self._arrays
        d = x[a["bonds"][:, 1]] - x[a["bonds"][:, 0]]
        return a["k_bond"] * (np.hypot(d[:, 0], d[:, 1]) - a["rest"])

    def nodes_of(self, x) -> np.ndarray:
        return np.asarray(x)[: self.n_nodes]

    def disks_of(self, x) -> np.ndarray:
        return np.asarray(x)[self.n_nodes:]

    def cavity_area(self, x) -> float:
        """Area inside the inner wall's centre-line, mm2."""
        return abs(polygon_area(np.asarray(x)[: self.ring.n_cells]))

    def outer_area(self, x) -> float:
        """Area inside the outer wall's centre-line, mm2."""
        return polygon_area(np.asarray(x)[self.ring.n_cells: self.n_nodes])

    def cord(self, x) -> tuple[float, float]:
        """``(length, f)``: the cord's length (hull perimeter, mm) and the fraction f of the
        outer wall's length that it touches."""
        outer = np.ascontiguousarray(np.asarray(x)[self.ring.n_cells: self.n_nodes])
        hull = kern.convex_hull(outer)
        loop = outer[hull]
        length = float(np.sum(np.linalg.norm(np.roll(loop, -1, axis=0) - loop, axis=1)))
        m = len(outer)
        on_hull = set(hull.tolist())
        pos = {v: i for i, v in enumerate(hull.tolist())}
        seg = np.linalg.norm(np.roll(outer, -1, axis=0) - outer, axis=1)
        touched = 0.0
        for j in range(m):
            nxt = (j + 1) % m
            if j in on_hull and nxt in on_hull and hull[(pos[j] + 1) % len(hull)] == nxt:
                touched += seg[j]
        return length, min(1.0, float(touched / seg.sum()))

    def contacts(self, x, threshold_n: float = 0.0) -> dict:
        """The contacts at ``x`` with force above ``threshold_n``.

        Returns a dict of arrays: ``pp`` (C, 2) disk pairs, ``pp_force`` (C,) N,
        ``pw`` (Q, 2) (disk, bond), ``pw_force`` (Q,) N, ``pw_point`` (Q, 2) the
        contact point on the wall's face.
        """
        x = np.asarray(x, dtype=float).reshape(-1, 2)
        a = self._arrays
        disks = x[self.n_nodes:]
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
            gap = dist - 0.5 * self.ring.wall_thickness
            rr = r[pw[:, 0]]
            xi = np.clip(1.0 - gap / rr, 0.0, None)
            force = a["eps_pw"] / rr * xi ** (st.alpha - 1.0)
            on = (xi > 0) & (force > threshold_n)
            normal = d / np.where(dist > 0, dist, 1.0)[:, None]
            out["pw"], out["pw_force"] = pw[on], force[on]
            out["pw_point"] = (c + 0.5 * self.ring.wall_thickness * normal)[on]
        else:
            out["pw"], out["pw_force"] = np.zeros((0, 2), dtype=np.int64), np.zeros(0)
            out["pw_point"] = np.zeros((0, 2))
        return out

    def describe(self) -> dict:
        """Plain data describing the model (for records)."""
        return {"ring": self.ring.parameters(), "fill": self.fill.to_dict(),
                "stiffness": self.stiffness.to_dict(), "n_disks": self.n_disks,
                "cell_seeds": list(self.cell_seeds),
                "packing_fraction": self.packing_fraction}

    @property
    def packing_fraction(self) -> float:
        """Mean packing fraction of the cells (disk area over free area)."""
        if not self.n_disks:
            return 0.0
        return float(np.pi * np.sum(self.radii_mm**2) / (self.ring.n_cells
                                                         * self.ring.cell_free_area))
