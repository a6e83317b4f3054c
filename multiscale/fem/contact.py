r"""Penalty contact, node to rigid plate and node to segment (DESIGN.md section 5).

Every contact is a list of *slave* nodes with a gap :math:`g_i` (> 0 open,
< 0 penetrating) that is affine in the unknowns for a given pairing,
:math:`g \approx g_0 + G\,\Delta u`. The penalty energy and its derivatives:

.. math:: \Pi_c = \tfrac12 \sum_i k_i \langle -g_i \rangle^2, \qquad
   r_c = -G^T (k \langle -g \rangle), \qquad K_c = G^T \mathrm{diag}(k\,[g \le 0])\, G.

The nodal spring :math:`k_i = \beta E\, h\, \ell_i / s_i` is the penalty
:math:`\varepsilon = \beta E / s_i` (MPa/mm: pressure per penetration, scaled
with E and the local element size :math:`s_i`) times the node's tributary area
:math:`\ell_i h` (:math:`\ell_i` half the length of its two boundary edges, h the
part's height). The contact pressure at node i is :math:`p_i = \varepsilon\langle-g_i\rangle`.
Penetrations are :math:`p s/(\beta E)`, a fraction 1/beta of the strain times the
element size, so the contact converges to the exact (impenetrable) one as the mesh
is refined; ``beta = 200`` by default (doubling it changes forces and widths by
far less than 1 %; see ``tests/fem/test_hertz.py``).

Node to segment (Wriggers, *Computational Contact Mechanics*, 2006, section 4.2):
each slave node is paired with the nearest master edge in the current
configuration; the normal and the projection are held fixed during one Newton
update (small sliding).

The master boundary is a polygon: at a vertex its normal jumps (by the angle
between the two edges), and a slave node pressed in next to a vertex is as near to
one edge as to the other, so the nearest-edge pairing, and with it the direction of
the node's force, jumps there. Newton's method may then cycle between the two
pairings of a node, each step landing on the other side of the vertex, without
either side being an equilibrium (the equilibrium lies on the switch, where the
facets' normal is set-valued). :meth:`NodeToSegment.evaluate` takes a given
``pairing`` so that the solver can hold it once it cycles
(:func:`multiscale.fem.solver.solve`); :meth:`NodeToSegment.pairing_holds` checks
the held pairing afterwards: each node's edge must be its nearest edge or share a
vertex with it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

__all__ = ["DEFAULT_PENALTY", "ContactState", "NodeToPlate", "NodeToSegment", "tributary"]

#: beta, the dimensionless penalty factor.
DEFAULT_PENALTY = 200.0


def tributary(points: np.ndarray, edges: np.ndarray, nodes: np.ndarray):
    """Tributary length and local size of ``nodes`` along boundary ``edges``.

    Returns ``(length, size)``, each shape (len(nodes),): half the summed length
    of the node's edges, and the mean length of its edges (mm).
    """
    lengths = np.linalg.norm(points[edges[:, 1]] - points[edges[:, 0]], axis=1)
    total = np.zeros(len(points))
    count = np.zeros(len(points))
    for column in (0, 1):
        np.add.at(total, edges[:, column], lengths)
        np.add.at(count, edges[:, column], 1.0)
    return 0.5 * total[nodes], total[nodes] / np.maximum(count[nodes], 1.0)


@dataclass(frozen=True, eq=False)
class ContactState:
    """One contact's gaps and their linearisation in the current configuration.

    Attributes
    ----------
    nodes : (n,) slave node indices
    gap : (n,) mm
    jacobian : sparse (n, n_dofs), ``G`` with ``dg = G du``
    stiffness : (n,) nodal springs k_i, N/mm
    area : (n,) tributary areas, mm^2
    pairing : (n,) int or None
        The master edge of each slave node (node to segment), None for a plate.
    margin : float
        Nodes with a gap up to ``margin`` (mm, >= 0) enter the tangent (not the
        residual): see :class:`NodeToSegment`.
    """

    nodes: np.ndarray
    gap: np.ndarray
    jacobian: sp.csr_matrix
    stiffness: np.ndarray
    area: np.ndarray
    pairing: np.ndarray | None = None
    margin: float = 0.0

    @property
    def penetration(self) -> np.ndarray:
        return np.maximum(-self.gap, 0.0)

    @property
    def forces(self) -> np.ndarray:
        """Normal contact force at each slave node, N (>= 0)."""
        return self.stiffness * self.penetration

    @property
    def pressure(self) -> np.ndarray:
        """Contact pressure at each slave node, MPa."""
        return self.forces / self.area

    @property
    def total_force(self) -> float:
        return float(self.forces.sum())

    def residual(self) -> np.ndarray:
        """r_c = -G^T (k <-g>), shape (n_dofs,)."""
        return -(self.jacobian.T @ self.forces)

    def tangent(self) -> sp.csr_matrix:
        """K_c = G^T diag(k [g <= margin]) G."""
        active = self.stiffness * (self.gap <= self.margin)
        return (self.jacobian.T @ sp.diags(active) @ self.jacobian).tocsr()


def _rows(n_rows, columns, values, n_dofs):
    """CSR matrix with ``columns``/``values`` of shape (n_rows, k)."""
    rows = np.repeat(np.arange(n_rows), columns.shape[1])
    return sp.csr_matrix((values.ravel(), (rows, columns.ravel())), shape=(n_rows, n_dofs))


class NodeToPlate:
    r"""Slave nodes against a rigid plate that translates along its normal.

    The plate's face passes through ``point`` (reference) with unit ``normal``
    pointing from the plate towards the body; its translation ``w`` along the
    normal is the unknown ``plate_dof``. Gap: :math:`g = n\cdot(x - p) - w`.

    Parameters
    ----------
    points : (n_nodes, 2) reference coordinates, mm
    nodal_dofs : (2, n_nodes) dof indices of the nodes
    edges : (n_edges, 2) the slave boundary
    youngs_modulus_mpa, thickness_mm : float
    point, normal : (2,)
    plate_dof : int
    n_dofs : int
    penalty : float
        beta of the module docstring.
    """

    def __init__(self, points, nodal_dofs, edges, youngs_modulus_mpa, thickness_mm, point,
                 normal, plate_dof, n_dofs, penalty=DEFAULT_PENALTY):
        self.nodes = np.unique(edges)
        length, size = tributary(points, edges, self.nodes)
        self.area = length * thickness_mm
        self.stiffness = penalty * youngs_modulus_mpa / size * self.area
        self.reference = points[self.nodes]
        self.normal = np.asarray(normal, float) / np.linalg.norm(normal)
        self.point = np.asarray(point, float)
        self.plate_dof = int(plate_dof)
        self.dofs = nodal_dofs[:, self.nodes].T
        self.n_dofs = int(n_dofs)
        n = len(self.nodes)
        columns = np.column_stack([self.dofs, np.full(n, self.plate_dof)])
        values = np.column_stack([np.tile(self.normal, (n, 1)), -np.ones(n)])
        self._jacobian = _rows(n, columns, values, self.n_dofs)

    def evaluate(self, u: np.ndarray, pairing=None) -> ContactState:
        """The gaps at ``u`` (``pairing`` is unused: a plate has one face)."""
        x = self.reference + u[self.dofs]
        gap = (x - self.point) @ self.normal - u[self.plate_dof]
        return ContactState(self.nodes, gap, self._jacobian, self.stiffness, self.area)

    def pairing_holds(self, u: np.ndarray, pairing) -> bool:
        """Always true: a plate has no pairing."""
        return True


class NodeToSegment:
    """Slave nodes of one body against the boundary edges of another.

    Parameters
    ----------
    points : (n_nodes, 2)
    nodal_dofs : (2, n_nodes)
    slave_edges, master_edges : (n, 2) node pairs
    master_inside : (n_master, 2)
        A point inside the master body next to each master edge (the centroid of
        the adjacent triangle), which orients the normals outwards.
    youngs_modulus_mpa, thickness_mm, n_dofs, penalty :
        as :class:`NodeToPlate` (E of the slave body).
    tangent_margin_mm : float
        Slave nodes whose gap is at most this (mm) enter the tangent, the residual
        being exact. Default 0: the consistent tangent. Where bodies start at zero gap
        and are held only by their contacts (disks in a cell), a node open by a
        micrometre would otherwise give no stiffness, and the first Newton update
        would push the bodies through each other; with a margin the update stops at
        the contact and the next iterations open the nodes that stay open. The
        converged state does not depend on it.
    """

    def __init__(self, points, nodal_dofs, slave_edges, master_edges, master_inside,
                 youngs_modulus_mpa, thickness_mm, n_dofs, penalty=DEFAULT_PENALTY,
                 tangent_margin_mm=0.0):
        self.tangent_margin_mm = float(tangent_margin_mm)
        self.nodes = np.unique(slave_edges)
        length, size = tributary(points, slave_edges, self.nodes)
        self.area = length * thickness_mm
        self.stiffness = penalty * youngs_modulus_mpa / size * self.area
        self.points = points
        self.nodal_dofs = nodal_dofs
        self.master = np.asarray(master_edges)
        a, b = points[self.master[:, 0]], points[self.master[:, 1]]
        tangent = b - a
        normal = np.column_stack([tangent[:, 1], -tangent[:, 0]])
        outward = np.einsum("ij,ij->i", normal, 0.5 * (a + b) - master_inside) > 0.0
        self.sign = np.where(outward, 1.0, -1.0)
        self.n_dofs = int(n_dofs)

    @classmethod
    def near(cls, points, nodal_dofs, slave_edges, master_edges, master_inside,
             youngs_modulus_mpa, thickness_mm, n_dofs, reach_mm, penalty=DEFAULT_PENALTY,
             tangent_margin_mm=0.0):
        """The contact of the parts of two bodies that lie within ``reach_mm`` of each
        other (many bodies: one contact per pair that can touch), or None if none do.

        Slave nodes within ``reach_mm`` of a master node are kept (with their edges), and
        the master edges with a node within ``2 reach_mm`` plus the longest master edge of
        a kept slave node, so that every kept node's nearest edge of the whole master
        boundary is among them while the bodies move less than ``reach_mm`` relative to
        each other. The pairing search then costs (kept slaves) x (kept masters).
        """
        from scipy.spatial import cKDTree

        slave_edges, master_edges = np.asarray(slave_edges), np.asarray(master_edges)
        master_nodes = np.unique(master_edges)
        longest = float(np.max(np.linalg.norm(points[master_edges[:, 1]]
                                              - points[master_edges[:, 0]], axis=1)))
        distance, _ = cKDTree(points[master_nodes]).query(points[slave_edges], k=1)
        keep = np.all(distance <= reach_mm + longest, axis=1)
        if not keep.any():
            return None
        slave_edges = slave_edges[keep]
        distance, _ = cKDTree(points[np.unique(slave_edges)]).query(points[master_edges], k=1)
        near = np.any(distance <= 2.0 * reach_mm + 2.0 * longest, axis=1)
        return cls(points, nodal_dofs, slave_edges, master_edges[near],
                   np.asarray(master_inside)[near], youngs_modulus_mpa, thickness_mm, n_dofs,
                   penalty, tangent_margin_mm)

    def _projections(self, u):
        """Slave positions (n, 2); master edge vectors (m, 2) and squared lengths (m,);
        the projection ``xi`` clipped to [0, 1] (n, m), the nearest point (n, m, 2) and
        the distance (n, m) of every slave node on every master edge."""
        disp = u[self.nodal_dofs.T]  # (n_nodes, 2)
        xs = self.points[self.nodes] + disp[self.nodes]
        xa = self.points[self.master[:, 0]] + disp[self.master[:, 0]]
        tangent = self.points[self.master[:, 1]] + disp[self.master[:, 1]] - xa
        length2 = np.einsum("ij,ij->i", tangent, tangent)
        xi = np.einsum("sij,ij->si", xs[:, None, :] - xa[None], tangent) / length2
        xi = np.clip(xi, 0.0, 1.0)
        nearest = xa[None] + xi[..., None] * tangent[None]
        distance = np.linalg.norm(xs[:, None, :] - nearest, axis=2)
        return xs, tangent, length2, xi, nearest, distance

    def evaluate(self, u: np.ndarray, pairing=None) -> ContactState:
        """The gaps at ``u``, each slave node on its nearest master edge or, if given, on
        ``pairing`` (n,) master edge indices (as ``ContactState.pairing``)."""
        xs, tangent, length2, xi, nearest, distance = self._projections(u)
        edge = np.argmin(distance, axis=1) if pairing is None else np.asarray(pairing)
        rows = np.arange(len(self.nodes))
        xi = xi[rows, edge]
        t = tangent[edge] / np.sqrt(length2[edge])[:, None]
        normal = self.sign[edge, None] * np.column_stack([t[:, 1], -t[:, 0]])
        gap = np.einsum("ij,ij->i", xs - nearest[rows, edge], normal)
        a, b = self.master[edge, 0], self.master[edge, 1]
        columns = np.column_stack([self.nodal_dofs[:, self.nodes].T, self.nodal_dofs[:, a].T,
                                   self.nodal_dofs[:, b].T])
        values = np.column_stack([normal, -(1.0 - xi)[:, None] * normal, -xi[:, None] * normal])
        jacobian = _rows(len(self.nodes), columns, values, self.n_dofs)
        return ContactState(self.nodes, gap, jacobian, self.stiffness, self.area, edge,
                            self.tangent_margin_mm)

    def pairing_holds(self, u: np.ndarray, pairing) -> bool:
        """Whether each slave node's edge in ``pairing`` is, at ``u``, its nearest master
        edge or one that shares a vertex with it (the node sits at that vertex)."""
        nearest = np.argmin(self._projections(u)[-1], axis=1)
        held = self.master[np.asarray(pairing)]
        near = self.master[nearest]
        shared = (held[:, :, None] == near[:, None, :]).any(axis=(1, 2))
        return bool(np.all(shared))
