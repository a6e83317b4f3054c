r"""Hand estimates of the ring's bulk and shear moduli, to set beside every measured one.

Pure numpy, from the geometry (:class:`multiscale.geometry.Ring`) and the springs
(:class:`multiscale.ring.stiffness.Stiffness`) alone. Notation: ``n`` cells, ``m`` outer
chords per cell, ``R`` and ``r`` the radii of the outer and inner nodes, wall thickness
``t``, height ``h``, ``E_w I = E_w h t^3/12``, ``L_o, L_i, L_r`` the outer chord, inner
chord and radial wall, ``A_0`` the cavity (inside the inner centre-line), ``k_theta`` a
hinge. The cord of tension ``T`` wraps the outer polygon (``f = 1``): it pushes every
outer node inward with ``2 T sin(pi/(n m))``, ``2 pi T`` in all, the pressure
``P = T/(R h)`` of the measurement. ``B = P/gamma`` with ``gamma = -dA/A_0``.

1. **Outer hoop** (``hoop_outer``). At every outer node the cord's push balances the
   two chords only if each carries the compression ``T`` (a regular polygon under
   equal nodal loads is funicular). A chord of prismatic ``L_o/(E_w t h)`` and two necks
   shortens by ``T/k_c``, ``1/k_c = L_o/(E_w t h) + 2 c_neck``: hoop strain
   ``eps = T/(EA)`` with ``EA = k_c L_o``. If the whole ring contracts like the outer
   hoop (uniform radial strain ``eps``, the inner wall following), the cavity strain is
   ``2 eps`` and ``B = EA/(2 R h)``: ``t/(2R) E`` for prismatic walls, the issue's 0.0068.
   Rigid radial walls instead move the inner nodes by the outer ``delta = eps R``:
   ``gamma = 2 delta/r`` and ``B`` is smaller by ``r/R`` (0.69); reported as
   ``hoop_outer_rigid_radial``.
2. **Both hoops** (``hoop_both``). Radial walls carry the push to the inner polygon: a
   hoop of radius ``rho`` has the radial stiffness ``K = 2 pi EA/rho`` (Roark, thin
   circular ring under uniform radial load, ``delta = p rho^2/(EA)``); the inner hoop in
   series with the ``n`` radial walls (``n k_r``), in parallel with the outer one, all at
   one ``delta``: ``B = (K_o + K_ir) r/(4 pi R h)`` (``t (1 + r/R)/(2R) E`` prismatic,
   radial walls rigid). A pin-jointed ring with ``m = 1``.
3. **Hinge-limited empty ring** (``hinge_empty``). With ``m >= 2`` the load path of 1-2
   is not taken: in the pin-jointed ring the outer polygon carries the cord statically
   determinately (chord forces ``T``), so the radial walls and the inner hoop carry
   nothing and the cavity does not change to first order (``B -> inf``, ``k_theta = 0``).
   The shortened outer wall of a cell flattens between its radial walls instead; only the
   hinges resist that, and they hand part of it to the inner hoop. The flattening is an
   inextensional mode of the outer wall: the cell-boundary node ``A`` moves inward by
   ``u`` and the inner outer nodes by ``w_j`` (shallow arc: the chords keep their
   lengths iff ``sum w_j = u``); its hinge rotations (``(w_{j+1} - 2 w_j + w_{j-1})/L_o``
   at an outer node, ``(w_1 - w_0)/L_o`` at the corners with the radial wall) cost
   ``1/2 k_theta Q u^2/L_o^2`` per cell, ``Q`` minimised over ``w`` (``Q = 9`` for
   ``m = 3``: ``w = u/2``, rotations ``3u/(2 L_o)`` at four corners; 24 for ``m = 2``).
   Energy balance (the chords' strain ``eps`` fixed by statics): node ``A`` moves by
   ``u = eps R k_m/(k_m + k_in)``, ``k_m = Q k_theta/L_o^2``, ``k_in = 2 EA_i sin(pi/n)/r``
   the inner hoop's stiffness per node in series with a radial wall. So
   ``B = EA_o r (k_m + k_in)/(2 R^2 h k_m)``, ``~ 1/k_theta``; plus ``hoop_both`` for
   the rest (this sum is the linear stiffness of the pin-and-hinge frame to 5 %,
   ``tests/ring/test_estimates.py``).
4. **Bowing inner wall** (``beam_outer``, filled cells). The cord's ``F_c = 2 pi T/n``
   per cell reaches the disks through the outer wall and goes to the inner wall; an inner
   chord pinned at its hinges under a mid-span force ``F`` deflects
   ``w = F L_i^3/(48 E_w I)`` (Timoshenko & Gere, Mechanics of Materials, simply
   supported beam, central load), with the elastic curve
   ``y(x) = F x (3 L^2 - 4 x^2)/(48 E_w I)`` on ``0 <= x <= L/2``, whose area is
   ``2 int_0^{L/2} y dx = 5 F L^4/(384 E_w I) = (5/8) w L`` (not the parabola's 2/3).
   The disk path is the outer middle chord bowing (``48 E_w I/L_o^3``), the contact chain
   and the inner chord in series, ``k_d``; it shares the outer wall's displacement with the
   outer hoop's ``k_h = 2 pi EA_o/(n R)`` per cell and takes ``s = k_d/(k_d + k_h)`` of
   ``F_c``. The inner walls alone give ``B_beam = A_0 k_i/((5/8) L_i 2 pi R h s)``,
   reported with ``s = 1`` (all of the cord through the disks: the softest filled ring).
5. **Contact chain** (``contacts_series``): ``n_across`` disks across the cell's depth
   (nearest integer of the free depth over the mean diameter, at least 1), two disk-wall
   and ``n_across - 1`` disk-disk contacts in series (for ``F = k delta^(alpha-1)``
   the secant ``F_ref/delta(F_ref)`` at ``F_ref`` = :data:`REFERENCE_FORCE_N`; Johnson,
   Contact Mechanics, sec. 4.2 for the line contact); moving each inner chord bodily:
   ``B = A_0 k_chain/(2 pi R h L_i)``. It enters ``k_d``; it matters when comparable to
   the walls' bending.
6. **Best B** (``ring_estimate``). Empty: ``hinge_empty`` (``hoop_both`` for ``m = 1``).
   Filled: the cavity strains of the two paths add,
   ``1/B = (1 - s)/B_empty + s/B_beam(s=1)``.
7. **Shear** (``shear_estimate``), the empty (unjammed) ring, hinges only: the cells
   follow a simple shear ``gamma_s`` of the annulus; each corner between a radial wall
   (angle ``phi``) and the hoop changes by ``gamma_s cos 2 phi`` (the shear strain in the
   rotated frame), four such corners per cell, ``<cos^2> = 1/2``: ``U = n k_theta
   gamma_s^2``. The driven element moves ``Delta = 2 R gamma_s`` relative to the clamped
   one, so ``k_s = 2U/Delta^2 = n k_theta/(2 R^2)``. For semi-axes ``a, b = r(1 +- gamma_s
   /2)`` the measured ``gamma = (a - b)/(sqrt 2 r) = gamma_s/sqrt 2`` and ``sigma = F/(2 R
   h)``: ``G = sqrt(2) k_s/h = sqrt(2) n k_theta/(2 R^2 h)``; 0 for free hinges. The
   shear-jammed filled ring is stiffer (its disks bear); this is its floor.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from multiscale._validate import finite_number
from multiscale.errors import ParameterError
from multiscale.geometry import Ring
from multiscale.ring.stiffness import Stiffness

__all__ = ["REFERENCE_FORCE_N", "HandEstimates", "estimates_table", "hand_estimates",
           "secant_stiffness"]

#: Contact force (N) at which a power-law contact is replaced by its secant stiffness.
REFERENCE_FORCE_N = 10.0
#: A measured-to-estimate ratio outside this range needs an explanation.
RATIO_RANGE = (0.5, 2.0)

_NAMES = ("hoop_outer", "hoop_outer_rigid_radial", "hoop_both", "hinge_empty",
          "beam_outer", "contacts_series", "ring_estimate", "shear_estimate")


@dataclass(frozen=True)
class HandEstimates:
    """Hand estimates of ``B`` and ``G`` (MPa) of one ring and fill; formulas: module doc.

    Attributes
    ----------
    hoop_outer, hoop_outer_rigid_radial, hoop_both, hinge_empty, beam_outer,
    contacts_series, ring_estimate : float
        Bulk-modulus estimates, MPa (``inf``: the path carries no cavity strain, e.g. no
        disks, or free hinges in an empty ring).
    shear_estimate : float
        Shear-modulus estimate, MPa (the hinges of the unjammed ring).
    youngs_modulus_mpa : float
        The particles' E, by which the estimates are normalised.
    share : float
        Fraction ``s`` of the cord's push that goes through the disks (0 empty).
    stiffness_n_per_mm : dict
        The springs behind them, N/mm: inner, outer and radial wall bending
        (``48 E_w I/L^3``), contact chain, disk path, hoop per cell, hinge mode per node.
    explain : dict
        One line per estimate: formula and assumption.
    """

    hoop_outer: float
    hoop_outer_rigid_radial: float
    hoop_both: float
    hinge_empty: float
    beam_outer: float
    contacts_series: float
    ring_estimate: float
    shear_estimate: float
    youngs_modulus_mpa: float
    share: float
    stiffness_n_per_mm: dict = field(default_factory=dict)
    explain: dict = field(default_factory=dict)

    def as_dict(self) -> dict:
        """Each estimate in MPa and over E (``<name>_mpa``, ``<name>_over_e``)."""
        out: dict = {}
        for name in _NAMES:
            value = getattr(self, name)
            out[f"{name}_mpa"] = value
            out[f"{name}_over_e"] = value / self.youngs_modulus_mpa
        return out

    def rows(self) -> list[dict]:
        """One row per estimate: name, modulus (B or G), MPa, over E, explanation."""
        return [{"name": name, "modulus": "G" if name == "shear_estimate" else "B",
                 "value_mpa": getattr(self, name),
                 "over_e": getattr(self, name) / self.youngs_modulus_mpa,
                 "explain": self.explain[name]} for name in _NAMES]


def secant_stiffness(k: float, alpha: float, force_n: float = REFERENCE_FORCE_N) -> float:
    """Secant ``F/delta`` of ``F = k delta^(alpha-1)`` at ``F = force_n``, N/mm."""
    delta = (force_n / k) ** (1.0 / (alpha - 1.0))
    return force_n / delta


def pinned_beam_stiffness(ei_nmm2: float, length_mm: float) -> float:
    """Mid-span stiffness of a pinned-pinned beam under a central force, ``48 E I/L^3``."""
    return 48.0 * ei_nmm2 / length_mm**3


def pinned_beam_area(force_n: float, ei_nmm2: float, length_mm: float) -> float:
    """Area swept by that beam's elastic curve, ``5 F L^4/(384 E I) = (5/8) w L``, mm2."""
    return 5.0 * force_n * length_mm**4 / (384.0 * ei_nmm2)


def lobe_factor(outer_segments: int) -> float:
    """``Q``: hinge energy ``1/2 k_theta Q (u/L_o)^2`` of the outer wall's flattening mode.

    The cell's end nodes move inward by ``u`` (``w_0 = w_m = -u``, ``w`` outward), its
    inner outer nodes by ``w_1 .. w_{m-1}`` with ``sum w_j = u`` (the chords keep their
    lengths); ``Q`` is the least sum of squared hinge rotations over ``w``, in units of
    ``(u/L_o)^2``; ``inf`` for ``m = 1`` (no such mode).
    """
    m = int(outer_segments)
    if m < 2:
        return math.inf
    # rotations as a linear map of the free w (length m-1) plus a constant (ends = -1)
    rows, const = [], []
    for j in range(m + 1):  # corners: j = 0 (A, with the radial wall), 1..m-1, m (D)
        row = np.zeros(m - 1)
        c = 0.0
        if j in (0, m):
            k = 0 if j == 0 else m - 2
            row[k] = 1.0
            c = 1.0  # w_free - w_end, w_end = -1
        else:
            for off, coef in ((-1, 1.0), (0, -2.0), (1, 1.0)):
                i = j + off
                if i in (0, m):
                    c += -coef
                else:
                    row[i - 1] += coef
        rows.append(row)
        const.append(c)
    a, b = np.array(rows), np.array(const)
    # minimise |a w + b|^2 subject to sum w = 1 (KKT)
    kkt = np.block([[2 * a.T @ a, np.ones((m - 1, 1))], [np.ones((1, m - 1)), np.zeros((1, 1))]])
    rhs = np.concatenate([-2 * a.T @ b, [1.0]])
    w = np.linalg.solve(kkt, rhs)[: m - 1]
    return float(np.sum((a @ w + b) ** 2))


def _check_disks(ring: Ring, radii, cells) -> tuple[np.ndarray, np.ndarray]:
    radii = np.atleast_1d(np.asarray(radii, dtype=float))
    cells = np.atleast_1d(np.asarray(cells, dtype=int)) if len(np.atleast_1d(cells)) \
        else np.zeros(0, dtype=int)
    if radii.size and (not np.all(np.isfinite(radii)) or float(radii.min()) <= 0.0):
        raise ParameterError(f"disk_radii_mm must be finite and > 0 mm, got {radii.tolist()!r}")
    if radii.size and 2.0 * float(radii.max()) > ring.largest_disk_diameter * (1 + 1e-9):
        raise ParameterError(
            f"a disk of radius {float(radii.max()):g} mm does not fit a cell (largest radius "
            f"{ring.largest_disk_diameter / 2:.4g} mm); give radii, not diameters")
    if cells.size and cells.size != radii.size:
        raise ParameterError(f"disk_cells has {cells.size} entries for {radii.size} disks; "
                             "give one cell per disk (or none: all disks spread evenly)")
    if cells.size and (cells.min() < 0 or cells.max() >= ring.n_cells):
        raise ParameterError(f"disk_cells must lie in 0..{ring.n_cells - 1}, got "
                             f"{sorted(set(cells.tolist()))!r}")
    return radii, cells


def hand_estimates(ring: Ring, stiffness: Stiffness, disk_radii_mm=(), disk_cells=(),
                   k_theta: float | None = None) -> HandEstimates:
    """The hand estimates of ``B`` and ``G`` for a ring, its springs and its fill.

    Parameters
    ----------
    ring : Ring
    stiffness : Stiffness
    disk_radii_mm : sequence of float, shape (n_disks,)
        Disk radii, mm: of one cell, every cell filled alike (``disk_cells`` empty), or of
        all disks with their cells; empty: the empty ring.
    disk_cells : sequence of int, shape (n_disks,)
        Cell of each disk (empty: ``disk_radii_mm`` is the fill of every cell).
    k_theta : float or None
        Hinge stiffness, N mm/rad (None: ``stiffness.k_theta_nmm_per_rad``).

    Returns
    -------
    HandEstimates

    Raises
    ------
    ParameterError
        for radii that are not positive or do not fit a cell, cells out of range, or a
        negative ``k_theta``.
    """
    if not isinstance(ring, Ring):
        raise ParameterError(f"ring must be a multiscale.geometry.Ring, got {type(ring).__name__}")
    if not isinstance(stiffness, Stiffness):
        raise ParameterError("stiffness must be a multiscale.ring.stiffness.Stiffness, got "
                             f"{type(stiffness).__name__} (use Stiffness.default())")
    kt = stiffness.k_theta_nmm_per_rad if k_theta is None else finite_number("k_theta", k_theta)
    if kt < 0.0:
        raise ParameterError(f"k_theta must be >= 0 N mm/rad (0: free hinges), got {kt!r}")
    radii, cells = _check_disks(ring, disk_radii_mm, disk_cells)

    n, m = ring.n_cells, ring.outer_segments
    big_r, r, h, t = ring.outer_radius, ring.inner_radius, ring.height, ring.wall_thickness
    lengths = ring.bond_lengths
    l_i, l_o, l_r = float(lengths[0]), float(lengths[n]), float(lengths[n * (1 + m)])
    k_chord = stiffness.bond_stiffness([l_i, l_o, l_r], necks=2)
    ea_i, ea_o, k_r = float(k_chord[0] * l_i), float(k_chord[1] * l_o), float(k_chord[2])
    ei = stiffness.bending_rigidity_nmm2(t, h)
    area0 = ring.cavity_area

    hoop_outer = ea_o / (2.0 * big_r * h)
    hoop_rigid = ea_o * r / (2.0 * big_r**2 * h)
    k_o_total = 2.0 * math.pi * ea_o / big_r
    k_in_node = 1.0 / (r / (2.0 * ea_i * math.sin(math.pi / n)) + 1.0 / k_r)
    k_ir_total = n * k_in_node
    hoop_both = (k_o_total + k_ir_total) * r / (4.0 * math.pi * big_r * h)
    q = lobe_factor(m)
    k_mode = q * kt / l_o**2 if math.isfinite(q) else math.inf
    if math.isinf(k_mode):
        hinge_empty = hoop_both
    elif k_mode == 0.0:
        hinge_empty = math.inf
    else:
        hinge_empty = ea_o * r * (k_mode + k_in_node) / (2.0 * big_r**2 * h * k_mode) + hoop_both

    k_inner = pinned_beam_stiffness(ei, l_i)
    k_outer = pinned_beam_stiffness(ei, l_o)
    k_radial = pinned_beam_stiffness(ei, l_r)
    k_hoop = k_o_total / n
    filled = radii.size > 0
    if filled:
        per_cell = radii.size / np.unique(cells).size if cells.size else radii.size
        depth = (big_r - r) - t  # free radial depth of a cell at its radial walls
        n_across = max(1, round(depth / (2.0 * float(np.mean(radii)))))
        n_across = min(n_across, max(1, round(per_cell)))
        k_pb = secant_stiffness(stiffness.k_pb_n_per_mm, stiffness.disk_wall_alpha)
        k_pp = secant_stiffness(stiffness.k_pp_n_per_mm, stiffness.alpha)
        k_chain = 1.0 / (2.0 / k_pb + (n_across - 1) / k_pp)
        k_disk = 1.0 / (1.0 / k_outer + 1.0 / k_chain + 1.0 / k_inner)
        share = k_disk / (k_disk + k_hoop)
        scale = area0 / (2.0 * math.pi * big_r * h)
        beam = scale * k_inner / (0.625 * l_i)
        contacts = scale * k_chain / l_i
        ring_b = 1.0 / ((1.0 - share) / hinge_empty + share / beam)
    else:
        n_across, k_chain, k_disk, share = 0, math.inf, 0.0, 0.0
        beam = contacts = math.inf
        ring_b = hinge_empty
    shear = math.sqrt(2.0) * n * kt / (2.0 * big_r**2 * h)

    explain = {
        "hoop_outer": f"outer hoop alone, whole ring contracting uniformly: EA/(2Rh), "
                      f"EA = {ea_o:.4g} N (necks in series)",
        "hoop_outer_rigid_radial": "outer hoop, inner nodes follow by the same delta (rigid "
                                   "radial walls): EA r/(2 R^2 h) = hoop_outer r/R",
        "hoop_both": "outer hoop || (inner hoop + radial walls in series), one radial delta: "
                     "(K_o + K_ir) r/(4 pi R h); walls do not bend",
        "hinge_empty": f"empty ring, m = {m}: the outer wall flattens (Q = {q:.3g}); hinges "
                       f"k_theta = {kt:.4g} hand k_m/(k_m + k_in) of it to the cavity; + "
                       "hoop_both",
        "beam_outer": "all of the cord through the disks to the inner chord, pinned beam, "
                      "mid-span force: A0 48EI/L^3 / ((5/8) L 2 pi R h)",
        "contacts_series": f"{n_across} disk(s) across a cell, {max(n_across - 1, 0)} disk-disk "
                           "+ 2 disk-wall contacts in series moving the inner chord bodily",
        "ring_estimate": ("empty: hinge_empty" if not filled else
                          f"filled: 1/B = (1-s)/hinge_empty + s/beam_outer, s = {share:.3g} "
                          "of the push through the disks"),
        "shear_estimate": "hinges only (unjammed ring): simple shear bends 4 corners per cell "
                          "by gamma_s cos 2phi: G = sqrt(2) n k_theta/(2 R^2 h)",
    }
    return HandEstimates(
        hoop_outer=hoop_outer, hoop_outer_rigid_radial=hoop_rigid, hoop_both=hoop_both,
        hinge_empty=hinge_empty, beam_outer=beam, contacts_series=contacts,
        ring_estimate=ring_b, shear_estimate=shear,
        youngs_modulus_mpa=stiffness.youngs_modulus_mpa, share=share,
        stiffness_n_per_mm={"inner_wall_bending": k_inner, "outer_wall_bending": k_outer,
                            "radial_wall_bending": k_radial, "contact_chain": k_chain,
                            "disk_path": k_disk, "outer_hoop_per_cell": k_hoop,
                            "inner_hoop_per_node": k_in_node, "hinge_mode_per_node": k_mode},
        explain=explain,
    )


def estimates_table(est: HandEstimates, measured: dict[str, float]) -> list[dict]:
    """Measured moduli beside the estimates: one row per estimate of the same modulus.

    Parameters
    ----------
    est : HandEstimates
    measured : dict
        ``{"B_over_E": ..., "G_over_E": ...}`` (either may be missing).

    Returns
    -------
    list of dict
        ``name, modulus, estimate_over_e, measured_over_e, ratio`` (measured/estimate),
        ``flag`` (``""`` inside [0.5, 2], else ``"explain: ..."``) and ``explain``.
    """
    unknown = set(measured) - {"B_over_E", "G_over_E"}
    if unknown:
        raise ParameterError(f"measured has unknown keys {sorted(unknown)!r}; use 'B_over_E' "
                             "and 'G_over_E'")
    out = []
    for row in est.rows():
        key = f"{row['modulus']}_over_E"
        if key not in measured:
            continue
        value = finite_number(key, measured[key])
        estimate = row["over_e"]
        ratio = value / estimate if estimate not in (0.0, math.inf) else math.nan
        lo, hi = RATIO_RANGE
        flag = "" if lo <= ratio <= hi else (
            f"explain: measured/estimate = {ratio:.3g} outside [{lo:g}, {hi:g}]")
        out.append({"name": row["name"], "modulus": row["modulus"],
                    "estimate_over_e": estimate, "measured_over_e": value, "ratio": ratio,
                    "flag": flag, "explain": row["explain"]})
    return out
