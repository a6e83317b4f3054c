r"""Measurements of a study's ramps: curves, fits, table rows and trends (no file I/O).

Uses :mod:`multiscale.measure` for the area strain, the local-slope B, the
ellipse fit, the shear strain and stress, the G fit in a force window and the
compression/rearrangement split; :mod:`multiscale.studies.trends` for the
trends against pressure. Every result is a frozen dataclass.

Shear strain: the paper's :math:`\gamma = (a - b)/(\sqrt2 r)` assumes a
circular cavity when the shear starts. After a bulk ramp the cavity is already
slightly elliptical, and under the tangential force the whole ring turns by
tens of degrees about its fixed cell, so the change of the fitted ellipse mixes
the turn of the initial ellipticity into the strain (it fell while the force
rose, and G came out negative). The strain is instead that of the affine map
fitted from the cavity nodes at the start of the shear to the current ones
(:func:`multiscale.measure.signed_shear_strain`): :math:`\mathrm{dev}(U - I)`
with :math:`U` the right stretch, along the direction of the first sheared
step. For a circular start its norm is the paper's formula exactly; it is blind
to the ring's rigid turn (reported as ``ring_rotation_deg``) and it goes down
when the cavity shears back, so a reversal shows instead of hiding in ``|.|``.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from multiscale.errors import MultiscaleError
from multiscale.measure import (
    CompressionFraction,
    ShearModulusFit,
    affine_fit,
    affine_shear_strain,
    area_strain,
    bulk_modulus,
    compression_fraction,
    fit_ellipse,
    shear_modulus,
    shear_stress,
    signed_shear_strain,
)
from multiscale.ring.estimates import HandEstimates, hand_estimates
from multiscale.studies.trends import ConfigurationTrends, configuration_trends

if TYPE_CHECKING:
    from multiscale.ring import Ramp, RingModel
    from multiscale.studies.runner import RealisationRun

__all__ = [
    "BulkCurve",
    "ConfigurationAnalysis",
    "ShearCurve",
    "TableRow",
    "analyse_configuration",
    "bulk_curve",
    "compression_of",
    "fit_shear",
    "ring_rotation_deg",
    "shear_curve",
]

#: Contacts carrying less than this force (N) are not part of a network.
NETWORK_THRESHOLD_N = 1e-4
#: Pressure bins of the compression fraction (equal bins from 0 to the top of the ramp).
COMPRESSION_BINS = 5


@dataclass(frozen=True, eq=False)
class BulkCurve:
    r"""A bulk ramp measured at every state; arrays of shape (n,).

    Attributes
    ----------
    pressure_mpa : array
        Equivalent pressure P (cord: :math:`T f/(R h)`), MPa.
    tension_n, cord_fraction : arrays
        Cord tension T (N, zero under hydrostatic pressure) and the fraction f of
        the outer wall it touches.
    area_strain : array
        :math:`(A_0 - A)/A_0` of the cavity.
    bulk_modulus_mpa : array
        :math:`B = dP/d\gamma_{area}` on the loading branch, MPa (NaN elsewhere).
    loading : bool array
        States up to the top of the ramp.
    rearranged : bool array
        States whose contact network differs from the previous state's.
    dissipated_nmm : array
        Energy dissipated since the previous state, N mm.
    """

    pressure_mpa: np.ndarray
    tension_n: np.ndarray
    cord_fraction: np.ndarray
    area_strain: np.ndarray
    bulk_modulus_mpa: np.ndarray
    loading: np.ndarray
    rearranged: np.ndarray
    dissipated_nmm: np.ndarray

    @property
    def is_cord(self) -> bool:
        """Whether the ramp was driven by the cord (else by hydrostatic pressure)."""
        return bool(np.any(self.tension_n))


def bulk_curve(model: RingModel, ramp: Ramp, a0: float | None = None) -> BulkCurve:
    """The :class:`BulkCurve` of ``ramp``; ``a0`` the reference cavity area (first state)."""
    p = ramp.column("pressure_equivalent_mpa")
    a = ramp.column("cavity_area_mm2")
    a0 = a[0] if a0 is None else a0
    strain = area_strain(a0, a)
    top = int(np.argmax(ramp.column("cord_tension_n") + ramp.column("pressure_mpa")))
    up = np.zeros(len(p), dtype=bool)
    up[: top + 1] = True
    b = np.full(len(p), np.nan)
    if top >= 2:
        try:
            b[: top + 1] = bulk_modulus(p[: top + 1], strain[: top + 1],
                                        window=min(5, top + 1)).modulus
        except MultiscaleError:
            pass
    return BulkCurve(p, ramp.column("cord_tension_n"), ramp.column("cord_fraction"), strain,
                     b, up, ramp.column("rearranged"), ramp.column("dissipated_nmm"))


def ring_rotation_deg(model: RingModel, ramp: Ramp) -> np.ndarray:
    """Rigid turn of the ring (all wall nodes) since the start of ``ramp``, degrees."""
    nodes = np.asarray(ramp.states)[:, : model.n_nodes]
    out = []
    for x in nodes:
        f, _ = affine_fit(nodes[0], x)
        u, _, vt = np.linalg.svd(f)
        r = u @ vt
        out.append(math.degrees(math.atan2(r[1, 0], r[0, 0])))
    return np.array(out)


@dataclass(frozen=True, eq=False)
class ShearCurve:
    r"""A shear ramp at one pressure measured at every state; arrays of shape (n,).

    Attributes
    ----------
    pressure_mpa : float
        The ramp's nominal pressure (the study's, which names its files).
    start_pressure_mpa : float
        The equivalent pressure of the state it starts from (the bulk ramp's nearest).
    force_n, stress_mpa : arrays
        Tangential force F (N) and :math:`\sigma = F/(2 R h)` (MPa).
    strain, strain_norm : arrays
        Signed affine shear strain of the cavity since the ramp's start and its
        norm (see the module docstring).
    a_mm, b_mm, ellipse_rms_mm : arrays
        Semi-axes of the ellipse fitted to the cavity and its rms residual.
    ring_rotation_deg : array
        The ring's rigid turn.
    loading : bool array
        States up to the largest force.
    rearranged : bool array
    dissipated_nmm : array
    ended : str
        Why its loading stopped (:attr:`multiscale.ring.ramp.Ramp.ended`).
    """

    pressure_mpa: float
    start_pressure_mpa: float
    force_n: np.ndarray
    stress_mpa: np.ndarray
    strain: np.ndarray
    strain_norm: np.ndarray
    a_mm: np.ndarray
    b_mm: np.ndarray
    ellipse_rms_mm: np.ndarray
    ring_rotation_deg: np.ndarray
    loading: np.ndarray
    rearranged: np.ndarray
    dissipated_nmm: np.ndarray
    ended: str = ""


def shear_curve(model: RingModel, ramp: Ramp, nominal_pressure_mpa: float | None = None
                ) -> ShearCurve:
    """The :class:`ShearCurve` of ``ramp``; ``nominal_pressure_mpa`` names it (default: the
    equivalent pressure at its start)."""
    cavity = np.asarray(ramp.states)[:, model.cavity_nodes]
    fits = [fit_ellipse(x) for x in cavity]
    # the sign of the strain is that of the imposed shear (its direction tensor), not of
    # the first step that happened to strain
    direction = ramp.shear.strain_direction() if ramp.shear is not None else None
    strain, _ = signed_shear_strain(cavity, direction=direction)
    force = ramp.column("shear_force_n")
    top = int(np.argmax(force))
    up = np.zeros(len(force), dtype=bool)
    up[: top + 1] = True
    return ShearCurve(
        pressure_mpa=float(ramp.steps[0].pressure_equivalent_mpa
                           if nominal_pressure_mpa is None else nominal_pressure_mpa),
        start_pressure_mpa=float(ramp.steps[0].pressure_equivalent_mpa), force_n=force,
        stress_mpa=shear_stress(force, model.ring.outer_radius, model.ring.height),
        strain=strain, strain_norm=affine_shear_strain(cavity),
        a_mm=np.array([f.semi_major for f in fits]),
        b_mm=np.array([f.semi_minor for f in fits]),
        ellipse_rms_mm=np.array([f.rms_residual for f in fits]),
        ring_rotation_deg=ring_rotation_deg(model, ramp), loading=up,
        rearranged=ramp.column("rearranged"), dissipated_nmm=ramp.column("dissipated_nmm"),
        ended=ramp.ended)


def fit_shear(curve: ShearCurve, force_window_n: tuple[float, float]
              ) -> tuple[ShearModulusFit | None, tuple[float, float]]:
    """G fitted to the loading branch of ``curve`` in the force window, and the window used.

    Where the reaction never reaches the window (a frictionless ring is a mechanism in
    shear: it turns on its hinges at a fraction of a newton) G is the small-strain slope
    instead, fitted over the loading steps up to half the largest reaction (at least
    three); the window returned says which. ``(None, window)`` if neither can be fitted.
    """
    sel = curve.loading
    f, g, s = curve.force_n[sel], curve.strain[sel], curve.stress_mpa[sel]
    window = (float(force_window_n[0]), float(force_window_n[1]))
    try:
        return shear_modulus(f, g, s, *window), window
    except MultiscaleError:
        pass
    top = float(np.max(f)) if len(f) else 0.0
    if top <= 0.0:
        return None, window
    half = max(0.5 * top, float(np.sort(f)[min(2, len(f) - 1)]))
    small = (0.0, half)
    try:
        return shear_modulus(f, g, s, *small), small
    except MultiscaleError:
        return None, small


def _networks(model: RingModel, ramp: Ramp, curve: BulkCurve) -> list:
    """The contact network of every state of the loading branch."""
    networks = []
    for x in ramp.states[: int(curve.loading.sum())]:
        c = model.contacts(x, threshold_n=NETWORK_THRESHOLD_N)
        networks.append((frozenset(map(tuple, c["pp"].tolist())),
                         frozenset(zip(c["pw"][:, 0].tolist(), c["pw_wall"].tolist(),
                                       strict=True))))
    return networks


def compression_of(model: RingModel, ramp: Ramp, curve: BulkCurve,
                   n_bins: int = COMPRESSION_BINS, top_mpa: float | None = None,
                   networks=None) -> CompressionFraction | None:
    """The compression fraction of the loading branch in ``n_bins`` equal pressure bins
    from 0 to ``top_mpa`` (default: the ramp's own top; an ensemble's realisations share
    the bins of their nominal top)."""
    up = curve.loading
    p_up = curve.pressure_mpa[up]
    top = float(p_up.max()) if top_mpa is None else float(top_mpa)
    edges = np.linspace(0.0, max(top, 1e-12), n_bins + 1)
    networks = _networks(model, ramp, curve) if networks is None else networks
    try:
        return compression_fraction(p_up, curve.area_strain[up], networks, edges)
    except MultiscaleError:
        return None


def _fraction_at(compression: CompressionFraction | None, pressure_mpa: float) -> float:
    """The compression fraction of the bin holding ``pressure_mpa`` (NaN outside)."""
    if compression is None:
        return math.nan
    edges = compression.bin_edges
    k = int(np.searchsorted(edges, pressure_mpa, side="right")) - 1
    if pressure_mpa == edges[-1]:
        k = len(edges) - 2
    return float(compression.fraction[k]) if 0 <= k < len(edges) - 1 else math.nan


@dataclass(frozen=True)
class TableRow:
    """One shear pressure of a configuration, MPa (field names: the columns of ``table.csv``)."""

    pressure_mpa: float
    pressure_over_E: float
    B_mpa: float
    B_over_E: float
    G_mpa: float
    G_over_E: float
    G_over_B: float
    G_fit_r2: float
    G_fit_points: int
    G_f_min_n: float
    G_f_max_n: float
    disk_wall_contacts: int
    ring_rotation_deg: float
    shear_rearrangements: int
    compression_fraction: float = math.nan

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


@dataclass(frozen=True, eq=False)
class ConfigurationAnalysis:
    """Everything measured on one configuration.

    Attributes
    ----------
    name : str
    youngs_modulus_mpa : float
        The particles' E, by which pressures and moduli are normalised.
    bulk : BulkCurve
    shears : tuple of ShearCurve
    fits : tuple of ShearModulusFit or None
        G of each shear curve (None where the window holds too few points).
    force_window_n : (float, float)
    rows : tuple of TableRow
    compression : CompressionFraction or None
        On the ramp's own bins (0 to its top), as written to its ``compression.csv``.
    trends : ConfigurationTrends
    estimates : HandEstimates or None
    realisation : int
        Its index in the configuration's ensemble.
    seed : int
        Its seed (imperfection and random fill).
    common_compression : CompressionFraction or None
        On the bins shared by the ensemble (0 to the bulk ramp's ``max_pressure_mpa``),
        averaged over the realisations in :mod:`multiscale.studies.ensemble`.
    sheet_plateau_n : float or None
        With the sheet's drag: the hand estimate of the reaction at which the ring slides
        on its sheet (:func:`sheet_plateau_n`), N.
    sheet_walls_plateau_n : float or None
        The same for the walls alone (the disks left behind), N.
    """

    name: str
    youngs_modulus_mpa: float
    bulk: BulkCurve
    shears: tuple[ShearCurve, ...]
    fits: tuple[ShearModulusFit | None, ...]
    force_window_n: tuple[float, float]
    rows: tuple[TableRow, ...]
    compression: CompressionFraction | None
    trends: ConfigurationTrends
    estimates: HandEstimates | None = None
    realisation: int = 0
    seed: int = 0
    common_compression: CompressionFraction | None = None
    sheet_plateau_n: float | None = None
    sheet_walls_plateau_n: float | None = None

    @property
    def sheared(self) -> bool:
        """Whether this realisation was sheared (its rows have G)."""
        return bool(self.shears)


def _row(bc: BulkCurve, sc: ShearCurve | None, fitted, ramp: Ramp | None, e: float,
         bulk: Ramp, pressure_mpa: float, compression: CompressionFraction | None) -> TableRow:
    """The row of one shear pressure; ``sc`` None for a realisation that is not sheared
    (its G columns NaN, at the bulk state where its shear would have started)."""
    up = np.flatnonzero(bc.loading)
    if sc is not None:
        p = sc.start_pressure_mpa
    else:
        p = float(bc.pressure_mpa[up[int(np.argmin(np.abs(bc.pressure_mpa[up]
                                                          - pressure_mpa)))]])
    i = up[int(np.argmin(np.abs(bc.pressure_mpa[up] - p)))]
    b = float(bc.bulk_modulus_mpa[i])
    fit, window = fitted if sc is not None else (None, (math.nan, math.nan))
    if fit is None:
        g, r2, npts = math.nan, math.nan, 0
    else:
        g, r2, npts = fit.modulus, fit.r_squared, fit.n_points
    rotation = float(sc.ring_rotation_deg[sc.loading][-1]) if sc is not None else math.nan
    rearrangements = int(np.sum(ramp.column("rearranged")[1:])) if ramp is not None else 0
    return TableRow(pressure_mpa=p, pressure_over_E=p / e, B_mpa=b, B_over_E=b / e, G_mpa=g,
                    G_over_E=g / e, G_over_B=g / b if b else math.nan, G_fit_r2=r2,
                    G_fit_points=npts, G_f_min_n=window[0], G_f_max_n=window[1],
                    disk_wall_contacts=int(bulk.steps[i].n_pw),
                    ring_rotation_deg=rotation, shear_rearrangements=rearrangements,
                    compression_fraction=_fraction_at(compression, p))


def analyse_configuration(run: RealisationRun) -> ConfigurationAnalysis:
    """Curves, G fits, one table row per shear pressure, compression fraction and trends
    of one realisation (a realisation that is not sheared: its bulk columns only)."""
    model = run.model
    e = model.stiffness.youngs_modulus_mpa
    window = run.spec.shear.force_window_n
    pressures = run.spec.shear.pressures_mpa
    bc = bulk_curve(model, run.bulk)
    curves = tuple(shear_curve(model, ramp, p)
                   for ramp, p in zip(run.shears, pressures, strict=False))
    fitted = tuple(fit_shear(sc, window) for sc in curves)
    fits = tuple(f for f, _ in fitted)
    networks = _networks(model, run.bulk, bc)
    compression = compression_of(model, run.bulk, bc, networks=networks)
    common = compression_of(model, run.bulk, bc, top_mpa=run.spec.bulk.max_pressure_mpa,
                            networks=networks)
    if curves:
        rows = tuple(_row(bc, sc, fit, ramp, e, run.bulk, p, compression)
                     for sc, fit, ramp, p in zip(curves, fitted, run.shears, pressures,
                                                 strict=True))
    else:
        rows = tuple(_row(bc, None, None, None, e, run.bulk, p, compression)
                     for p in pressures)
    fill = model.fill
    trends = configuration_trends(
        run.name, [r.pressure_over_E for r in rows], [r.G_over_E for r in rows],
        [r.B_over_E for r in rows], [r.G_over_B for r in rows], [r.G_fit_r2 for r in rows],
        single_disk_mm=fill.diameter_mm if fill.kind == "single" else None,
        sheared=bool(curves))
    estimates = hand_estimates(model.ring, model.stiffness, model.radii_mm, model.disk_cells)
    return ConfigurationAnalysis(run.name, e, bc, curves, fits, tuple(window), rows,
                                 compression, trends, estimates, run.realisation, run.seed,
                                 common, sheet_plateau_n(model),
                                 sheet_plateau_n(model, disks=False))


def sheet_plateau_n(model: RingModel, disks: bool = True) -> float | None:
    r"""The reaction at which the sheared ring slides on its sheet, N (None without the
    sheet's drag).

    Hand estimate: the ring turns rigidly about its clamp and every part drags with
    :math:`\mu_s W_i` at its distance from the clamp; for parts spread evenly over a
    circle of radius R through the clamp the mean distance is :math:`4R/\pi`, and the
    grip pulls at the arm 2R: :math:`F = \mu_s W (4R/\pi)/(2R) = (2/\pi) \mu_s W`.
    ``disks=False``: the walls' weight only, the lower bound where the disks touch no wall
    and stay where they are (a loose single disk in its cell).
    """
    from multiscale.ring.friction import weights_n

    fr = model.friction
    if not fr.active or fr.substrate_mu <= 0.0:
        return None
    nodes, disk_weights = weights_n(model, fr.infill)
    weight = float(nodes.sum() + (disk_weights.sum() if disks else 0.0))
    return 2.0 / math.pi * fr.substrate_mu * weight
