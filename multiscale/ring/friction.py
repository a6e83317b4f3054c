r"""Friction of the ring as built: Coulomb contacts that remember, turning disks, the sheet.

:class:`Friction` holds the physical parameters; :class:`FrictionState` the history a
quasi-static ramp carries from one converged step to the next (the tangential springs'
elongations and the substrate's); :func:`advance` turns the state at the end of a step
into the next step's history and the work dissipated in the step. The law itself is the
compiled kernel :mod:`multiscale.ring._friction`.

Parameters and their sources (mm, N):

- ``mu_pp``, ``mu_pw`` = 0.4: dry sliding of printed PLA on printed PLA. The paper does
  not measure it; reported values of PLA on PLA sit between about 0.3 and 0.5, and 0.4
  is the value of the issue that asks for it.
- ``kappa`` = :math:`k_t/k_n = 2(1-\nu)/(2-\nu)` = 0.79 for PLA's :math:`\nu = 0.35`:
  Mindlin's ratio of the tangential to the normal stiffness of an elastic contact
  (Mindlin, J. Appl. Mech. 16, 259, 1949; Johnson, *Contact Mechanics*, 1985, ch. 7),
  applied to the tangent normal stiffness of the contact law.
- The substrate: the paper's ring rests on a PET sheet dusted with corn starch, and a
  filled ring takes a force of O(1 N) to slide across it. Each part presses on the sheet
  with its weight, from its printed mass (:func:`printed_mass_g`: PLA at 1.24 g/cm3, two
  perimeters and solid top and bottom layers, 20 % infill inside, PrusaSlicer's 0.20 mm
  profile for the MK3S); the 7-particle ring weighs 1.89 N (walls 0.56 N, disks 1.33 N),
  so the paper's 1 N gives ``substrate_mu`` = 0.53 (:data:`SUBSTRATE_MU`; the tests
  recompute it from the weights). A stick displacement of ``stick_mm`` = 0.01 mm before a
  part slides regularises the rigid-plastic drag (its stiffness ``cap / stick``, about
  1 N/mm for a disk, is a thousandth of a contact's).

``Friction.none()`` (all zero) is the frictionless model of part 1, bit for bit.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, replace
from typing import TYPE_CHECKING

import numpy as np

from multiscale._validate import finite_number
from multiscale.calibration import PLA_POISSON
from multiscale.errors import ParameterError
from multiscale.ring import _friction

if TYPE_CHECKING:
    from multiscale.ring.model import RingModel

__all__ = ["PLA_DENSITY_G_CM3", "SUBSTRATE_MU", "Friction", "FrictionState", "advance",
           "mindlin_ratio", "printed_mass_g", "weights_n"]

#: Density of PLA (g/cm3), Prusament PLA's data sheet.
PLA_DENSITY_G_CM3 = 1.24
#: Standard gravity, m/s2.
GRAVITY = 9.81
#: The slicer's shells (PrusaSlicer 0.20 mm QUALITY, Prusa i3 MK3S): 2 perimeters of
#: 0.45 mm extrusion width; 5 top and 4 bottom solid layers of 0.2 mm.
PERIMETER_SHELL_MM = 2 * 0.45
TOP_BOTTOM_MM = (5 + 4) * 0.2
#: The paper's infill.
PAPER_INFILL = 0.2
#: The force that slides a filled ring across the starch-covered sheet (the paper: O(1 N)).
PAPER_SLIDING_FORCE_N = 1.0
#: mu of the starch-covered PET sheet: the paper's sliding force over the printed weight of
#: the 7-particle ring (1.0 N / 1.89 N; ``tests/ring/test_friction.py`` recomputes it).
SUBSTRATE_MU = 0.53


def mindlin_ratio(poisson: float = PLA_POISSON) -> float:
    r"""Mindlin's :math:`k_t/k_n = 2(1-\nu)/(2-\nu)` for two bodies of the same material."""
    return 2.0 * (1.0 - poisson) / (2.0 - poisson)


def printed_mass_g(area_mm2, perimeter_mm, height_mm: float, infill: float = PAPER_INFILL):
    """Mass of an FDM-printed prism (g): solid shells, ``infill`` inside.

    The shells are the perimeters (:data:`PERIMETER_SHELL_MM` deep from the outline) and
    the top and bottom layers (:data:`TOP_BOTTOM_MM` together); a part thinner than its
    shells is solid. ``area_mm2`` and ``perimeter_mm`` may be arrays.
    """
    area = np.asarray(area_mm2, dtype=float)
    core_area = np.clip(area - PERIMETER_SHELL_MM * np.asarray(perimeter_mm, dtype=float),
                        0.0, None)
    core_height = max(height_mm - TOP_BOTTOM_MM, 0.0)
    solid = area * height_mm - (1.0 - infill) * core_area * core_height
    return solid * 1e-3 * PLA_DENSITY_G_CM3


@dataclass(frozen=True)
class Friction:
    """Friction parameters of the ring (see the module's text for their sources).

    Attributes
    ----------
    mu_pp, mu_pw : float
        Coulomb coefficients disk-disk and disk-wall.
    kappa : float
        Tangential over normal contact stiffness.
    rotation : bool
        The disks turn (False: they slide only, a comparison).
    substrate_mu : float
        Coulomb coefficient of the parts on the sheet (0: no drag).
    infill : float
        Infill of the printed parts, for their weight.
    stick_mm : float
        Displacement of a part on the sheet before it slides.
    """

    mu_pp: float = 0.4
    mu_pw: float = 0.4
    kappa: float = mindlin_ratio()
    rotation: bool = True
    substrate_mu: float = SUBSTRATE_MU
    infill: float = PAPER_INFILL
    stick_mm: float = 0.01

    def __post_init__(self):
        for name in ("mu_pp", "mu_pw", "substrate_mu"):
            value = finite_number(name, getattr(self, name), ParameterError)
            if value < 0:
                raise ParameterError(f"{name} = {value:g} is negative; a Coulomb coefficient "
                                     "is >= 0 (0: no friction)")
            object.__setattr__(self, name, value)
        for name in ("kappa", "stick_mm"):
            value = finite_number(name, getattr(self, name), ParameterError)
            if value <= 0:
                raise ParameterError(f"{name} = {value:g} must be > 0")
            object.__setattr__(self, name, value)
        infill = finite_number("infill", self.infill, ParameterError)
        if not 0.0 <= infill <= 1.0:
            raise ParameterError(f"infill = {infill:g} is not a fraction; give 0..1 (0.2: the "
                                 "paper's 20 %)")
        object.__setattr__(self, "infill", infill)
        object.__setattr__(self, "rotation", bool(self.rotation))

    @classmethod
    def none(cls) -> Friction:
        """No friction at all: the frictionless model."""
        return cls(mu_pp=0.0, mu_pw=0.0, substrate_mu=0.0)

    @property
    def contacts(self) -> bool:
        """The contacts have friction."""
        return self.mu_pp > 0.0 or self.mu_pw > 0.0

    @property
    def active(self) -> bool:
        return self.contacts or self.substrate_mu > 0.0

    @property
    def turning(self) -> bool:
        """The state carries the disks' arc coordinates."""
        return self.contacts and self.rotation

    def with_(self, **changes) -> Friction:
        return replace(self, **changes)

    def to_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_dict(cls, data) -> Friction:
        if data is None:
            return cls.none()
        return cls(**data)


def weights_n(model: RingModel, infill: float) -> tuple[np.ndarray, np.ndarray]:
    """``(node weights, disk weights)``, N: the printed walls lumped to their segments'
    ends, and the disks.

    A wall segment weighs its length times the wall's thickness and height, printed
    (:func:`printed_mass_g`); half of it rests on each end node.
    """
    ring, walls = model.ring, model.structure
    t, h = ring.wall_thickness, ring.height
    lengths = walls.rest_lengths_mm
    segment = printed_mass_g(lengths * t, 2 * (lengths + t), h, infill) * GRAVITY * 1e-3
    nodes = np.zeros(model.n_nodes)
    np.add.at(nodes, walls.bonds[:, 0], 0.5 * segment)
    np.add.at(nodes, walls.bonds[:, 1], 0.5 * segment)
    r = model.radii_mm
    disks = printed_mass_g(np.pi * r**2, 2 * np.pi * r, h, infill) * GRAVITY * 1e-3
    return nodes, np.asarray(disks, dtype=float)


@dataclass(frozen=True, eq=False)
class FrictionState:
    """The friction's history at a converged state ``x``.

    Attributes
    ----------
    x : (rows, 2) array
        The state it belongs to (the next step's displacements count from it).
    ut_pp, ut_pw : (P,), (Q,) arrays
        Elastic tangential elongations of the candidate disk-disk and disk-wall pairs
        (:attr:`RingModel.candidate_pairs`), mm; 0 for pairs not in contact.
    anchor : (rows, 2) array
        Elastic elongations of the substrate's stick springs, mm.
    """

    x: np.ndarray
    ut_pp: np.ndarray
    ut_pw: np.ndarray
    anchor: np.ndarray

    @classmethod
    def fresh(cls, model: RingModel, x) -> FrictionState:
        """No history: every spring unstretched at ``x`` (a ring just assembled)."""
        pp, pw = model.candidate_pairs
        x = np.ascontiguousarray(x, dtype=float).reshape(-1, 2).copy()
        return cls(x, np.zeros(len(pp)), np.zeros(len(pw)), np.zeros_like(x))

    def to_dict(self) -> dict:
        """The history without the state (a ramp stores the states already)."""
        return {"ut_pp": self.ut_pp.tolist(), "ut_pw": self.ut_pw.tolist(),
                "anchor": self.anchor.tolist()}

    @classmethod
    def from_dict(cls, data: dict, x) -> FrictionState:
        x = np.ascontiguousarray(x, dtype=float).reshape(-1, 2).copy()
        state = cls(x, np.asarray(data["ut_pp"], dtype=float),
                    np.asarray(data["ut_pw"], dtype=float),
                    np.asarray(data["anchor"], dtype=float).reshape(-1, 2))
        if state.anchor.shape != x.shape:
            raise ParameterError(f"friction history of {state.anchor.shape[0]} rows for a "
                                 f"state of {x.shape[0]}; it belongs to another model")
        return state


def advance(model: RingModel, x, history: FrictionState) -> tuple[FrictionState, float]:
    """The history at the converged state ``x`` of a step that started from ``history``,
    and the work friction dissipated in the step (N mm, >= 0)."""
    x = np.ascontiguousarray(x, dtype=float).reshape(-1, 2)
    s = model.system_arrays(history)
    a = model._arrays
    st = model.stiffness
    ut_pp = np.zeros_like(history.ut_pp)
    ut_pw = np.zeros_like(history.ut_pw)
    anchor = np.zeros_like(history.anchor)
    f = np.zeros_like(x)
    _stored, lost = _friction.friction_forces(
        x, f, model.n_nodes, s["rot0"], a["radii"], 0.5 * model.ring.wall_thickness,
        a["bonds"], a["pp"], a["eps_pp"], float(st.alpha), a["pw"],
        np.arange(len(a["pw"]), dtype=np.int64), a["eps_pw"],
        float(st.disk_wall_alpha), s["mu_pp"], s["mu_pw"], s["kappa"], s["x0"],
        s["ut_pp"], s["ut_pw"], s["sub_cap"], s["sub_k"], s["anchor"], s["start_pp"],
        s["start_pw"], True, True, ut_pp, ut_pw, anchor, a["pw_group"], a["n_groups"])
    return FrictionState(x.copy(), ut_pp, ut_pw, anchor), float(lost)
