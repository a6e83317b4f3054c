r"""Penalty contact, node to rigid plate and node to segment, frictionless or with
Coulomb penalty friction (DESIGN.md section 5).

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

**Coulomb penalty friction** (``friction`` mu > 0; Wriggers 2006, sections 5.2 and
10.3; LAMMPS' ``tangential linear_history``). Each slave node carries a tangential
penalty spring of stiffness :math:`k_{t,i} = \kappa k_i` (``tangential_factor``
kappa, default 1: the same penalty scale as the normal; it is a penalty, not a
physical compliance, which the bodies' own elasticity supplies). The slip increment
of the load step is the relative displacement of the slave node and of the master's
material point under it, along the master's unit tangent :math:`\tau` (oriented with
the outward normal, :math:`n \times \tau = 1`):

.. math:: \Delta s_i = \tau\cdot\big[\Delta u_s - (1-\xi)\,\Delta u_a - \xi\,\Delta u_b\big]
   = T_i\,\Delta u,

:math:`\Delta u = u - u_n` since the last converged (committed) state, which is the
change of the convected coordinate of the projection point times the edge length,
:math:`(\xi - \xi_n)\lVert x_b - x_a\rVert`, to first order (small sliding within a
step, as the normal part assumes; exact for a master that does not turn). For a plate
:math:`\Delta s_i = \tau\cdot\Delta u_s` (the plate moves along its normal only).
Elastic predictor and radial return (:func:`coulomb_return`):

.. math:: f^\mathrm{tr}_i = f_{n,i} + k_{t,i}\,\Delta s_i, \qquad
   f_i = \begin{cases} f^\mathrm{tr}_i & |f^\mathrm{tr}_i| \le \mu F_{N,i}
   \ \text{(stick)}\\ \mu F_{N,i}\,\operatorname{sign} f^\mathrm{tr}_i &
   \text{otherwise (slide)}\end{cases}

with :math:`F_{N,i} = k_i\langle -g_i\rangle` and :math:`f = 0` at an open node. The
force on the slave node is :math:`-f_i\tau` (and its reaction on the master
nodes, weighted :math:`1-\xi, \xi`: the two sum to zero), so the residual gains
:math:`T^T f` and the tangent the consistent

.. math:: K_t = T^T \mathrm{diag}(k_t\,[\mathrm{stick}])\,T
   - T^T \mathrm{diag}(\mu k\,\operatorname{sign} f\,[\mathrm{slide}])\,G,

unsymmetric in slip (the sliding force follows the normal force; the turning of
:math:`\tau` and the change of :math:`\xi` are left out, as in the normal part).
The history is the tangential force :math:`f_n` and the state :math:`u_n` of the last
converged load step: :meth:`NodeToSegment.commit` (called by
:func:`multiscale.fem.solver.solve` at the end of every converged step or sub-step)
stores them; a node that opens loses its force. Iterations and failed attempts do not
touch it. Storing the force (not the spring's stretch) keeps the history meaningful
when the penalty is rescaled (the cell's first-step continuation). With
``friction = 0`` none of this runs: the states, residuals and tangents are the
frictionless ones, bit for bit, and ``commit`` does nothing.

Solvers: plain Newton (``NewtonOptions(method="newton", damping=0)``, the consistent
tangent above, unsymmetric where nodes slide) or the condensed method
(``NewtonOptions(method="condensed")``: the slips linearised as the gaps are, Tresca
iterated to Coulomb in its small problem, :mod:`multiscale.fem._condensed_friction`,
which reads each state's ``slip`` and ``committed_force``); the damped iteration, whose
merit is the energy, refuses friction.

Limits: small sliding per step (a node that slides by more than an edge in one step
is measured on its new edge); the answer at the stick-slip limit depends on the load
step (path dependence is physics, but the step size is numerics).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import scipy.sparse as sp

from multiscale._validate import finite_number, positive
from multiscale.errors import ParameterError

__all__ = ["DEFAULT_PENALTY", "DEFAULT_TANGENTIAL_FACTOR", "ContactState", "NodeToPlate",
           "NodeToSegment", "coulomb_return", "tributary"]

#: beta, the dimensionless penalty factor.
DEFAULT_PENALTY = 200.0
#: kappa, the tangential penalty spring over the normal one, k_t = kappa k_i.
DEFAULT_TANGENTIAL_FACTOR = 1.0


def coulomb_return(committed, slip, normal_force, stiffness, friction):
    r"""Elastic predictor and radial return of the tangential penalty springs.

    :math:`f^\mathrm{tr} = f_n + k_t\,\Delta s`; stick if
    :math:`|f^\mathrm{tr}| \le \mu F_N`, else :math:`f = \mu F_N \operatorname{sign}
    f^\mathrm{tr}` (Wriggers 2006, eq. 5.22 in its 1D form). All arrays (n,).

    Parameters
    ----------
    committed : tangential forces of the last converged state, N
    slip : slip increments since then, mm
    normal_force : F_N >= 0, N (0: an open node, whose force is 0)
    stiffness : k_t, N/mm
    friction : mu >= 0

    Returns
    -------
    force : (n,) tangential forces, N
    stick : (n,) bool, the nodes that stick (an open node sticks with force 0)
    """
    trial = np.where(normal_force > 0.0, committed + stiffness * slip, 0.0)
    limit = friction * normal_force
    stick = np.abs(trial) <= limit
    return np.where(stick, trial, limit * np.sign(trial)), stick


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
    friction : float
        mu; the attributes below are None when it is 0 (frictionless).
    tangential_jacobian : sparse (n, n_dofs) or None
        ``T`` with the slip increment ``ds = T du``.
    tangential_force : (n,) or None
        f, N: the force on the slave node is ``-f tau`` (module docstring).
    tangential_stiffness : (n,) or None
        k_t, N/mm.
    stick : (n,) bool or None
    direction : (n, 2) or None
        The unit tangent tau at each slave node.
    slip : (n,) or None
        The slip increments since the last converged state, ``T (u - u_n)``, mm.
    committed_force : (n,) or None
        The tangential forces of the last converged state (the history f_n), N.
    """

    nodes: np.ndarray
    gap: np.ndarray
    jacobian: sp.csr_matrix
    stiffness: np.ndarray
    area: np.ndarray
    pairing: np.ndarray | None = None
    margin: float = 0.0
    friction: float = 0.0
    tangential_jacobian: sp.csr_matrix | None = None
    tangential_force: np.ndarray | None = None
    tangential_stiffness: np.ndarray | None = None
    stick: np.ndarray | None = None
    direction: np.ndarray | None = None
    slip: np.ndarray | None = None
    committed_force: np.ndarray | None = None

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

    @property
    def total_tangential_force(self) -> float:
        """Sum of the tangential forces f (N, signed along each node's tau); 0 without
        friction."""
        return 0.0 if self.tangential_force is None else float(self.tangential_force.sum())

    def friction_forces(self) -> np.ndarray:
        """The friction's nodal forces on both bodies, -T^T f, shape (n_dofs,) (zeros
        without friction)."""
        if self.tangential_jacobian is None:
            return np.zeros(self.jacobian.shape[1])
        return -(self.tangential_jacobian.T @ self.tangential_force)

    def residual(self) -> np.ndarray:
        """r_c = -G^T (k <-g>) (+ T^T f with friction), shape (n_dofs,)."""
        normal = -(self.jacobian.T @ self.forces)
        if self.tangential_jacobian is None:
            return normal
        return normal + self.tangential_jacobian.T @ self.tangential_force

    def tangent(self) -> sp.csr_matrix:
        """K_c = G^T diag(k [g <= margin]) G (+ the friction's K_t of the module
        docstring, unsymmetric where nodes slide)."""
        active = self.stiffness * (self.gap <= self.margin)
        normal = (self.jacobian.T @ sp.diags(active) @ self.jacobian).tocsr()
        if self.tangential_jacobian is None:
            return normal
        tj = self.tangential_jacobian
        stick = self.tangential_stiffness * (self.stick & (self.gap <= self.margin))
        slide = np.where(self.stick, 0.0,
                         self.friction * self.stiffness * np.sign(self.tangential_force))
        return (normal + tj.T @ sp.diags(stick) @ tj
                - tj.T @ sp.diags(slide) @ self.jacobian).tocsr()


def _rows(n_rows, columns, values, n_dofs):
    """CSR matrix with ``columns``/``values`` of shape (n_rows, k)."""
    rows = np.repeat(np.arange(n_rows), columns.shape[1])
    return sp.csr_matrix((values.ravel(), (rows, columns.ravel())), shape=(n_rows, n_dofs))


class _History:
    """The tangential springs' history of a contact (module docstring): the committed
    forces (n,) and state (n_dofs,); nothing when ``friction`` is 0."""

    def _init_friction(self, friction, tangential_factor):
        self.friction = finite_number("friction", friction)
        if self.friction < 0.0:
            raise ParameterError(f"friction must be >= 0 (Coulomb's mu), got {friction!r}")
        self.tangential_factor = positive("tangential_factor", tangential_factor)
        self.reset_history()

    def reset_history(self) -> None:
        """Forget the slip history: no tangential force, the reference state at rest."""
        self._committed_force = np.zeros(len(self.nodes))
        self._committed_u = np.zeros(self.n_dofs)

    def commit(self, state: ContactState, u: np.ndarray) -> None:
        """Make the converged ``state`` at ``u`` the history of the next load step (a
        no-op without friction)."""
        if self.friction == 0.0:
            return
        self._committed_force = state.tangential_force.copy()
        self._committed_u = np.array(u, dtype=float)

    def _frictional(self, state: ContactState, columns, values, u) -> ContactState:
        """``state`` with the tangential springs: ``columns``/``values`` (n, k) the rows
        of T."""
        tj = _rows(len(self.nodes), columns, values, self.n_dofs)
        slip = tj @ (u - self._committed_u)
        k_t = self.tangential_factor * self.stiffness
        force, stick = coulomb_return(self._committed_force, slip, state.forces, k_t,
                                      self.friction)
        return replace(state, friction=self.friction, tangential_jacobian=tj,
                       tangential_force=force, tangential_stiffness=k_t, stick=stick,
                       slip=slip, committed_force=self._committed_force.copy())


class NodeToPlate(_History):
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
    friction : float
        Coulomb's mu (>= 0; 0: frictionless). The plate does not move along its face:
        the slip is the slave node's tangential displacement.
    tangential_factor : float
        kappa, k_t = kappa k_i (with friction).
    """

    def __init__(self, points, nodal_dofs, edges, youngs_modulus_mpa, thickness_mm, point,
                 normal, plate_dof, n_dofs, penalty=DEFAULT_PENALTY, friction=0.0,
                 tangential_factor=DEFAULT_TANGENTIAL_FACTOR):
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
        self._init_friction(friction, tangential_factor)

    def evaluate(self, u: np.ndarray, pairing=None) -> ContactState:
        """The gaps at ``u`` (``pairing`` is unused: a plate has one face)."""
        x = self.reference + u[self.dofs]
        gap = (x - self.point) @ self.normal - u[self.plate_dof]
        state = ContactState(self.nodes, gap, self._jacobian, self.stiffness, self.area)
        if self.friction == 0.0:
            return state
        tau = np.tile([-self.normal[1], self.normal[0]], (len(self.nodes), 1))
        state = self._frictional(state, self.dofs, tau, u)
        return replace(state, direction=tau)

    def pairing_holds(self, u: np.ndarray, pairing) -> bool:
        """Always true: a plate has no pairing."""
        return True


class NodeToSegment(_History):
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
    friction, tangential_factor : float
        Coulomb's mu (>= 0; 0: frictionless) and kappa (k_t = kappa k_i), module
        docstring.
    """

    def __init__(self, points, nodal_dofs, slave_edges, master_edges, master_inside,
                 youngs_modulus_mpa, thickness_mm, n_dofs, penalty=DEFAULT_PENALTY,
                 tangent_margin_mm=0.0, friction=0.0,
                 tangential_factor=DEFAULT_TANGENTIAL_FACTOR):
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
        self._init_friction(friction, tangential_factor)

    @classmethod
    def near(cls, points, nodal_dofs, slave_edges, master_edges, master_inside,
             youngs_modulus_mpa, thickness_mm, n_dofs, reach_mm, penalty=DEFAULT_PENALTY,
             tangent_margin_mm=0.0, friction=0.0,
             tangential_factor=DEFAULT_TANGENTIAL_FACTOR):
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
                   penalty, tangent_margin_mm, friction, tangential_factor)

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
        state = ContactState(self.nodes, gap, jacobian, self.stiffness, self.area, edge,
                             self.tangent_margin_mm)
        if self.friction == 0.0:
            return state
        tau = np.column_stack([-normal[:, 1], normal[:, 0]])  # n x tau = 1
        tangential = np.column_stack([tau, -(1.0 - xi)[:, None] * tau, -xi[:, None] * tau])
        state = self._frictional(state, columns, tangential, u)
        return replace(state, direction=tau)

    def pairing_holds(self, u: np.ndarray, pairing) -> bool:
        """Whether each slave node's edge in ``pairing`` is, at ``u``, its nearest master
        edge or one that shares a vertex with it (the node sits at that vertex)."""
        nearest = np.argmin(self._projections(u)[-1], axis=1)
        held = self.master[np.asarray(pairing)]
        near = self.master[nearest]
        shared = (held[:, :, None] == near[:, None, :]).any(axis=(1, 2))
        return bool(np.all(shared))
