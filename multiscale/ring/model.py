r"""The whole ring in the DEM: wall bonds, corner hinges, disks, and loads (DESIGN.md section 3).

A :class:`RingModel` binds a :class:`multiscale.geometry.Ring`, the disks that
fill its cells (:class:`Fill`) and the stiffnesses (:class:`Stiffness`):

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
Loads (:class:`multiscale.ring.loads.Load`) enter the energy as potentials and
:meth:`RingModel.relax` minimises with a compiled FIRE 2.0 loop; every result
is checked for states that cannot exist (:meth:`RingModel.check`).
"""

from __future__ import annotations

import logging
import math
from dataclasses import asdict, dataclass, field, fields
from functools import cached_property
from pathlib import Path

import numpy as np

from multiscale._validate import finite_number, integer_at_least, positive_length
from multiscale.calibration import PLA_YOUNGS_MPA, Calibration
from multiscale.dem.fire import FireParams
from multiscale.dem.packing import Packing, packing_from_spec
from multiscale.errors import (
    ConfigError,
    ConvergenceError,
    ParameterError,
    RingCollapseError,
)
from multiscale.geometry import Ring
from multiscale.geometry.polygon import polygon_area
from multiscale.ring import _kernels as kern

__all__ = ["PART_NAMES", "Fill", "RingModel", "Stiffness", "Relaxation"]

log = logging.getLogger(__name__)

#: Names of the energy parts, in the order of :attr:`Relaxation.parts`.
PART_NAMES = ("bond", "hinge", "contact", "pressure", "cord", "shear")

#: Default force tolerance (N) on the largest force on a node or disk.
FORCE_TOLERANCE_N = 1e-6


# ------------------------------------------------------------------ stiffness
@dataclass(frozen=True)
class Stiffness:
    """Stiffnesses of the ring DEM (mm, N).

    Attributes
    ----------
    k_pp_n_per_mm, k_pb_n_per_mm : float
        Contact stiffness disk-disk and disk-wall (force per overlap).
    k_theta_nmm_per_rad : float
        Rotational stiffness of every cell corner (0: free hinges).
    wall_axial_rigidity_n : float
        E A of the walls; bond b has ``k_b = E A / L_b``.
    wall_n_per_mm : float or None
        If given, one axial stiffness for every bond instead of ``E A / L``.
    youngs_modulus_mpa : float
        The particles' E, by which pressures and moduli are normalised.
    alpha : float
        Contact exponent (2: linear springs, 5/2: Hertz).
    source : str
        Where the values came from (``"default"``, a file path, ``"parameters"``).
    """

    k_pp_n_per_mm: float
    k_pb_n_per_mm: float
    k_theta_nmm_per_rad: float
    wall_axial_rigidity_n: float
    wall_n_per_mm: float | None = None
    youngs_modulus_mpa: float = PLA_YOUNGS_MPA
    alpha: float = 2.0
    source: str = "parameters"

    def __post_init__(self):
        for name in ("k_pp_n_per_mm", "k_pb_n_per_mm", "wall_axial_rigidity_n",
                     "youngs_modulus_mpa"):
            object.__setattr__(self, name, positive_length(name, getattr(self, name),
                                                           ParameterError))
        k = finite_number("k_theta_nmm_per_rad", self.k_theta_nmm_per_rad)
        if k < 0.0:
            raise ParameterError(f"k_theta_nmm_per_rad must be >= 0 (0: free hinges), got {k!r}")
        object.__setattr__(self, "k_theta_nmm_per_rad", k)
        if self.wall_n_per_mm is not None:
            object.__setattr__(self, "wall_n_per_mm",
                               positive_length("wall_n_per_mm", self.wall_n_per_mm,
                                               ParameterError))
        alpha = finite_number("alpha", self.alpha)
        if alpha <= 1.0:
            raise ParameterError(f"alpha must be > 1, got {alpha!r}")

    @classmethod
    def from_calibration(cls, calibration: Calibration, source: str | None = None,
                         **overrides) -> Stiffness:
        """The stiffnesses of a calibration record; keyword overrides win."""
        values = dict(
            k_pp_n_per_mm=calibration.k_pp_n_per_mm, k_pb_n_per_mm=calibration.k_pb_n_per_mm,
            k_theta_nmm_per_rad=calibration.k_theta_nmm_per_rad,
            wall_axial_rigidity_n=calibration.wall_axial_rigidity_n,
            youngs_modulus_mpa=calibration.particle_youngs_modulus_mpa,
            source=source or calibration.source,
        )
        values.update({k: v for k, v in overrides.items() if v is not None})
        return cls(**values)

    @classmethod
    def default(cls, **overrides) -> Stiffness:
        """:meth:`multiscale.calibration.Calibration.default` (closed-form PLA estimates)."""
        return cls.from_calibration(Calibration.default(), source="default", **overrides)

    @classmethod
    def from_file(cls, path: str | Path, **overrides) -> Stiffness:
        """The stiffnesses of a calibration record file (JSON, written by the FEM)."""
        return cls.from_calibration(Calibration.from_json(path), source=str(path), **overrides)

    def bond_stiffness(self, lengths_mm) -> np.ndarray:
        """Axial stiffness of bonds of the given rest lengths, N/mm."""
        lengths = np.asarray(lengths_mm, dtype=float)
        if self.wall_n_per_mm is not None:
            return np.full_like(lengths, self.wall_n_per_mm)
        return self.wall_axial_rigidity_n / lengths

    def to_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict) -> Stiffness:
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(data) - known)
        if unknown:
            raise ConfigError(f"unknown stiffness key(s) {', '.join(unknown)}; valid keys are "
                              f"{', '.join(sorted(known))}")
        return cls(**data)


# ----------------------------------------------------------------------- fills
_FILL_KINDS = ("packing", "random", "single", "empty")


@dataclass(frozen=True)
class Fill:
    """What fills the cells.

    Attributes
    ----------
    kind : str
        ``"packing"`` (one configuration of a ``packings.json``, the same in every
        cell), ``"random"`` (jammed packings made separately in every cell),
        ``"single"`` (one disk per cell, at the centre of the largest inscribed
        circle) or ``"empty"``.
    packing : str
        ``"PATH/packings.json:K"`` for ``kind="packing"``.
    n_disks : int
        Disks per cell for ``kind="random"``.
    diameter_mm : float
        Diameter for ``kind="single"``.
    seed : int
        Master seed of ``kind="random"``; cell k uses the k-th seed drawn from it.
    """

    kind: str
    packing: str = ""
    n_disks: int = 0
    diameter_mm: float = 0.0
    seed: int = 0

    def __post_init__(self):
        if self.kind not in _FILL_KINDS:
            raise ParameterError(f"fill kind {self.kind!r} is not one of {', '.join(_FILL_KINDS)}")
        if self.kind == "packing" and not self.packing:
            raise ParameterError("a packing fill needs packing='PATH/packings.json:K'")
        if self.kind == "random":
            integer_at_least("n_disks", self.n_disks, 1)
        if self.kind == "single":
            object.__setattr__(self, "diameter_mm",
                               positive_length("diameter_mm", self.diameter_mm, ParameterError))

    @classmethod
    def parse(cls, text: str, seed: int = 0) -> Fill:
        """A fill from its short form.

        ``"empty"``, ``"disk:44.5"`` (one disk of 44.5 mm per cell),
        ``"random:25"`` (25 jammed disks per cell, from ``seed``), or a packing
        ``"PATH/packings.json[:K]"``.
        """
        text = str(text).strip()
        if text == "empty":
            return cls("empty")
        head, _, rest = text.partition(":")
        if head in ("disk", "single"):
            try:
                return cls("single", diameter_mm=float(rest))
            except ValueError:
                raise ParameterError(f"fill {text!r}: give a diameter in mm, e.g. disk:44.5") \
                    from None
        if head == "random":
            if not rest.isdigit():
                raise ParameterError(f"fill {text!r}: give a number of disks, e.g. random:25")
            return cls("random", n_disks=int(rest), seed=int(seed))
        return cls("packing", packing=text)

    @property
    def label(self) -> str:
        if self.kind == "single":
            return f"one {self.diameter_mm:g} mm disk"
        if self.kind == "random":
            return f"{self.n_disks} random disks (seed {self.seed})"
        if self.kind == "packing":
            return f"packing {self.packing}"
        return "empty"

    def to_dict(self) -> dict:
        return asdict(self)


def _resolve_packing_path(spec: str) -> str:
    """``spec`` with its path found: as given, else relative to the repository, else in the
    package data.

    The package ships the enumerated packings of the default cell
    (``multiscale/data/packings/N6/packings.json`` and ``N7``), so a path ending in
    ``packings/N7/packings.json`` (as in the study files and ``multiscale run``) works from
    any directory, also after ``pip install .``.
    """
    path, sep, index = spec.rpartition(":")
    if not sep or not index.isdigit():
        path, sep, index = spec, "", ""
    candidate = Path(path)
    if not candidate.exists() and not candidate.is_absolute():
        repo = Path(__file__).resolve().parents[2] / candidate
        packaged = _packaged_packings(candidate)
        if repo.exists():
            candidate = repo
        elif packaged is not None:
            candidate = packaged
    return f"{candidate}{sep}{index}"


def _packaged_packings(path: Path) -> Path | None:
    """The shipped ``packings/<NK>/packings.json`` whose last two parts match ``path``."""
    from importlib.resources import files

    if len(path.parts) < 2 or path.name != "packings.json":
        return None
    shipped = files("multiscale") / "data" / "packings" / path.parts[-2] / "packings.json"
    return Path(str(shipped)) if shipped.is_file() else None


def packing_on_cell(ring: Ring, packing: Packing, k: int) -> np.ndarray:
    """Disk centres (mm) of ``packing`` (given in cell 0's frame) mapped onto cell ``k``.

    Raises
    ------
    ConfigError
        if the packing was made for a different cell shape or wall thickness.
    """
    cell0 = ring.cells[0].centerline.vertices
    verts = packing.cell_vertices_mm
    if verts.shape != cell0.shape or not np.allclose(verts, cell0, atol=1e-6, rtol=0):
        raise ConfigError(
            "the packing was made for a different cell: its vertices "
            f"{np.round(verts, 3).tolist()} differ from cell 0 of this ring "
            f"{np.round(cell0, 3).tolist()}; enumerate packings for this ring's cell")
    if abs(packing.wall_thickness_mm - ring.wall_thickness) > 1e-9:
        raise ConfigError(
            f"the packing was made for walls {packing.wall_thickness_mm:g} mm thick, the ring's "
            f"are {ring.wall_thickness:g} mm")
    angle = 2.0 * math.pi * k / ring.n_cells
    c, s = math.cos(angle), math.sin(angle)
    rot = np.array([[c, -s], [s, c]])
    return packing.positions_mm @ rot.T


def _fill_disks(ring: Ring, fill: Fill):
    """(radii, cells, positions, seeds) of the disks of ``fill``."""
    n = ring.n_cells
    if fill.kind == "empty":
        return np.zeros(0), np.zeros(0, dtype=np.int64), np.zeros((0, 2)), ()
    if fill.kind == "single":
        radius = fill.diameter_mm / 2.0
        centre, r_max = ring.cells[0].free_region.inscribed_circle()
        if radius > r_max * 1.05:
            raise ParameterError(
                f"a {fill.diameter_mm:g} mm disk does not fit a cell (largest "
                f"{2 * r_max:.3f} mm, and at most 5% more is allowed as pre-compression)")
        one = Packing(positions_mm=[centre], radii_mm=[radius], phi=0.0,
                      cell_vertices_mm=ring.cells[0].centerline.vertices,
                      wall_thickness_mm=ring.wall_thickness)
        pos = np.vstack([packing_on_cell(ring, one, k) for k in range(n)])
        return np.full(n, radius), np.arange(n, dtype=np.int64), pos, ()
    if fill.kind == "packing":
        packing = packing_from_spec(_resolve_packing_path(fill.packing))
        pos = np.vstack([packing_on_cell(ring, packing, k) for k in range(n)])
        radii = np.tile(packing.radii_mm, n)
        cells = np.repeat(np.arange(n, dtype=np.int64), packing.n_disks)
        return radii, cells, pos, ()
    # random: jammed packings made separately in every cell
    try:
        from multiscale.dem.jamming import jam
    except ImportError:
        raise ConfigError("random fills need multiscale.dem.jamming (jamming lands with "
                          "issue 3)") from None
    seeds = tuple(int(s) for s in np.random.SeedSequence(fill.seed).generate_state(n))
    radii, cells, pos = [], [], []
    for k in range(n):
        result = jam(ring.cells[k], fill.n_disks, seed=seeds[k])
        if not result.valid:
            raise ConvergenceError(f"jamming {fill.n_disks} disks in cell {k} (seed "
                                   f"{seeds[k]}) failed: {result.reason}")
        radii.append(np.asarray(result.radii_mm, dtype=float))
        pos.append(np.asarray(result.positions_mm, dtype=float))
        cells.append(np.full(len(result.radii_mm), k, dtype=np.int64))
    return np.concatenate(radii), np.concatenate(cells), np.vstack(pos), seeds


# -------------------------------------------------------------------- results
@dataclass(frozen=True, eq=False)
class Relaxation:
    """A converged minimisation.

    Attributes
    ----------
    x : (n_nodes + n_disks, 2) array
        Nodes then disk centres, mm.
    energy_nmm : float
        Total potential (internal energy plus load potentials), N mm.
    parts : (6,) array
        Its parts, named by :data:`PART_NAMES`, N mm.
    n_steps : int
        FIRE steps.
    max_force_n : float
        Largest force on a node or disk at the end, N.
    """

    x: np.ndarray
    energy_nmm: float
    parts: np.ndarray
    n_steps: int
    max_force_n: float

    @property
    def internal_energy_nmm(self) -> float:
        """Stored elastic energy: bonds, hinges and contacts, N mm."""
        return float(self.parts[:3].sum())


@dataclass(frozen=True, eq=False)
class KernelLoad:
    """A load as the arrays the compiled kernels read (see :mod:`multiscale.ring.loads`)."""

    p_h: float = 0.0
    tension: float = 0.0
    nodes: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    forces: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    reference: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    fixed: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))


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
        radii, cells, pos, seeds = _fill_disks(ring, fill)
        return cls(ring, stiffness, radii, cells, pos, fill, seeds)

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
    def energy_and_forces(self, x, load: KernelLoad = KernelLoad()):
        """``(energy, parts, forces)`` at ``x``; forces (N + D, 2) are minus the gradient.

        Rows of fixed nodes get zero force.
        """
        x = np.ascontiguousarray(x, dtype=float).reshape(-1, 2)
        f = np.zeros_like(x)
        parts = np.zeros(kern.N_PARTS)
        u = kern.ring_energy_forces(x, f, *self._args(load), parts)
        return float(u), parts, f

    def stiffness_matrix(self, x, load: KernelLoad = KernelLoad(), step_mm: float = 1e-6,
                         dofs=None):
        """The Hessian of the total potential by central differences of the compiled forces.

        Exact up to O(step^2) where the energy is smooth; symmetrised. ``dofs``: the
        flat coordinates (``2 * point + axis``) to keep, e.g. the free ones of a shear
        ramp (the rows of fixed nodes carry no force, so their columns are meaningless);
        default all. Returns ``(len(dofs), len(dofs))``, N/mm.
        """
        x = np.ascontiguousarray(x, dtype=float).reshape(-1, 2)
        flat = x.reshape(-1)
        keep = np.arange(flat.size) if dofs is None else np.asarray(dofs, dtype=np.int64)
        h = np.zeros((len(keep), len(keep)))
        for col, i in enumerate(keep):
            xp = flat.copy()
            xm = flat.copy()
            xp[i] += step_mm
            xm[i] -= step_mm
            fp = self.energy_and_forces(xp, load)[2].reshape(-1)[keep]
            fm = self.energy_and_forces(xm, load)[2].reshape(-1)[keep]
            h[:, col] = -(fp - fm) / (2.0 * step_mm)
        return 0.5 * (h + h.T)

    # ----------------------------------------------------------- minimising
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

    def relax(self, x, load: KernelLoad = KernelLoad(),
              force_tolerance_n: float = FORCE_TOLERANCE_N,
              max_steps: int = 2_000_000, fire: FireParams = FireParams(dt=0.1, dt_max_factor=10.0),
              chunk: int = 50_000, where: str = "") -> Relaxation:
        """FIRE-minimise from ``x`` under ``load`` until every force is below the tolerance.

        Runs the compiled loop in chunks of ``chunk`` steps and checks the state
        between chunks (:meth:`check`), so a ring that collapses is stopped early.

        Raises
        ------
        ConvergenceError
            if the tolerance is not reached within ``max_steps`` steps.
        RingCollapseError
            if walls pass through walls or disks leave their cells.
        """
        tol = positive_length("force_tolerance_n", force_tolerance_n, ParameterError)
        x = np.ascontiguousarray(x, dtype=float).reshape(-1, 2).copy()
        v = np.zeros_like(x)
        dt = fire.dt / math.sqrt(self.stiffest_rate())
        scalars = fire.initial_scalars(dt)
        params = fire.kernel_params()
        f = np.zeros_like(x)
        parts = np.zeros(kern.N_PARTS)
        system = kern.RingSystem(*self._args(load), parts)
        done = 0
        while True:
            energy, n, status, fmax, scalars = kern.ring_fire(
                system, x, v, f, scalars, params, tol, min(chunk, max_steps - done))
            done += int(n)
            self.check(x, where=where)
            if status == 0:
                break
            if status == 2 or done >= max_steps:
                reason = "stuck (too many uphill steps)" if status == 2 else "step limit"
                raise ConvergenceError(
                    f"{where or 'relaxation'}: FIRE did not converge ({reason} after {done} "
                    f"steps, largest force {fmax:.3g} N > tolerance {tol:g} N); raise max_steps "
                    "or the tolerance")
        log.debug("%s: converged in %d FIRE steps, max force %.2g N", where, done, fmax)
        return Relaxation(x, float(energy), parts.copy(), done, float(fmax))

    # -------------------------------------------------------------- checks
    def check(self, x, where: str = "", max_overlap: float = 0.5) -> None:
        """Raise :class:`RingCollapseError` for a state that cannot exist.

        Walls (centre-lines) without a common node closer than the wall
        thickness, a cell polygon that is not simple or has no positive area, a
        disk whose centre left its cell or that overlaps a wall face by more
        than ``max_overlap`` of its radius.
        """
        x = np.ascontiguousarray(x, dtype=float).reshape(-1, 2)
        a = self._arrays
        prefix = f"{where}: " if where else ""
        if not np.all(np.isfinite(x)):
            raise RingCollapseError(f"{prefix}positions are not finite (the minimiser blew up)")
        k = kern.bad_cells(x, a["loops"])
        if k >= 0:
            raise RingCollapseError(f"{prefix}cell {k} turned inside out or its walls cross "
                                    "(the ring collapsed; the load is beyond what it can carry)")
        b1, b2, d = kern.closest_walls(x, a["bonds"], self.ring.wall_thickness)
        if b1 >= 0:
            raise RingCollapseError(
                f"{prefix}walls {b1} and {b2} pass through each other (centre-lines "
                f"{d:.3g} mm apart, walls {self.ring.wall_thickness:g} mm thick); the ring "
                "collapsed under the load")
        if self.n_disks:
            j, over = kern.escaped_disks(x, self.n_nodes, a["loops"], self.disk_cells,
                                         a["radii"], 0.5 * self.ring.wall_thickness, max_overlap)
            if j >= 0:
                raise RingCollapseError(
                    f"{prefix}disk {j} of cell {self.disk_cells[j]} passes through a wall "
                    f"(overlap {over:.3g} of its radius, allowed {max_overlap:g})")

    # ------------------------------------------------------------- measures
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
