"""Checks of ring states: collapse (states that cannot exist) and stability (the Hessian).

- :func:`check_state` raises :class:`multiscale.errors.RingCollapseError` for walls
  through walls, cells turned inside out and disks that left their cells (bound as
  :meth:`RingModel.check`; the relaxation runs it between chunks of FIRE steps);
- :func:`stiffness_matrix` is the Hessian of the total potential by central differences
  of the compiled forces (bound as :meth:`RingModel.stiffness_matrix`);
- :func:`unstable_mode` finds a direction of negative curvature at a converged state,
  confirmed by the energy itself, along which the quasi-static driver pushes an
  unstable equilibrium (a symmetric ring beyond its buckling load).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from multiscale.errors import ParameterError, RingCollapseError
from multiscale.ring import _kernels as kern
from multiscale.ring.loads import NO_LOAD, KernelLoad

if TYPE_CHECKING:
    from multiscale.ring.model import RingModel

__all__ = ["ESCAPE_AMPLITUDE_MM", "MAX_ESCAPES", "check_state", "stale_lists_error",
           "stiffness_matrix", "unstable_mode"]


def check_state(model: RingModel, x, where: str = "", max_overlap: float = 0.5) -> None:
    """Raise :class:`RingCollapseError` for a state that cannot exist.

    Walls (centre-lines) without a common node closer than the wall thickness (half
    of it when walls touch in the model: the contact's penalty lets the faces overlap
    a little, a centre-line closer than t/2 went through), a cell polygon that is not
    simple or has no positive area, a disk whose centre left its cell or that overlaps
    a wall face by more than ``max_overlap`` of its radius.
    """
    x = np.ascontiguousarray(x, dtype=float).reshape(-1, 2)
    a = model._arrays
    prefix = f"{where}: " if where else ""
    if not np.all(np.isfinite(x)):
        raise RingCollapseError(f"{prefix}positions are not finite (the minimiser blew up)")
    k = kern.bad_cells(x, a["loops"])
    if k >= 0:
        raise RingCollapseError(f"{prefix}cell {k} turned inside out or its walls cross "
                                "(the ring collapsed; the load is beyond what it can carry)")
    t = model.ring.wall_thickness
    b1, b2, d = kern.closest_walls(x, a["bonds"], 0.5 * t if model.as_built.wall_contact else t)
    if b1 >= 0:
        raise RingCollapseError(
            f"{prefix}walls {b1} and {b2} pass through each other (centre-lines "
            f"{d:.3g} mm apart, walls {model.ring.wall_thickness:g} mm thick); the ring "
            "collapsed under the load")
    if model.n_disks:
        j, over = kern.escaped_disks(x, model.n_nodes, a["loops"], model.disk_cells,
                                     a["radii"], 0.5 * model.ring.wall_thickness, max_overlap)
        if j >= 0:
            raise RingCollapseError(
                f"{prefix}disk {j} of cell {model.disk_cells[j]} passes through a wall "
                f"(overlap {over:.3g} of its radius, allowed {max_overlap:g})")


def stale_lists_error() -> ParameterError:
    """The error for contact lists used at a state they no longer cover."""
    from multiscale.ring.model import WALL_SKIN_MM

    return ParameterError(
        "the contact lists are stale for this state (a wall node or disk moved more than "
        f"{WALL_SKIN_MM / 2:g} mm since they were made); list them again with "
        "model.wall_contacts(x)")


def stiffness_matrix(model: RingModel, x, load: KernelLoad = NO_LOAD, step_mm: float = 1e-6,
                     dofs=None, contacts=None, history=None) -> np.ndarray:
    """The Hessian of the total potential by central differences of the compiled forces.

    Exact up to O(step^2) where the energy is smooth; symmetrised. ``dofs``: the
    flat coordinates (``2 * point + axis``) to keep, e.g. the free ones of a shear
    ramp (the rows of fixed nodes carry no force, so their columns are meaningless);
    default all. Returns ``(len(dofs), len(dofs))``, N/mm. The wall-contact list is
    ``contacts`` or made once, at ``x``; with friction, the tangential springs count from
    ``history`` (default: unstretched at ``x``): the tangent stiffness of the sticking
    contacts.
    """
    x = np.ascontiguousarray(x, dtype=float).reshape(-1, 2)
    contacts = model.wall_contacts(x) if contacts is None else contacts
    history = model.friction_history(x, history)
    keep = np.arange(x.size) if dofs is None else np.asarray(dofs, dtype=np.int64)
    h, stale = kern.ring_hessian(model.system(load, contacts, history), x,
                                 np.ascontiguousarray(keep, dtype=np.int64), float(step_mm))
    if stale:
        raise stale_lists_error()
    return 0.5 * (h + h.T)


#: Largest push (mm) along an unstable mode, and how many pushes a step may take.
ESCAPE_AMPLITUDE_MM = 0.05
MAX_ESCAPES = 10
#: Finite-difference step of the stability check's Hessian (mm). Contacts make the
#: potential only piecewise smooth; steps of 1e-6-1e-8 mm gave step-dependent negative
#: eigenvalues of tens of N/mm at converged shear states, 1e-9 mm none.
STABILITY_STEP_MM = 1e-9
#: Length (mm) of the energy probe that confirms a negative curvature.
PROBE_MM = 1e-3


def unstable_mode(model: RingModel, x, kl: KernelLoad,
                  threshold: float = 1e-2, history=None) -> np.ndarray | None:
    """A displacement along a negative curvature of the potential at ``x``, or None.

    The lowest eigenpair of the Hessian over the free coordinates (fixed nodes
    excluded: their rows carry no force) at ``STABILITY_STEP_MM``; a candidate with
    eigenvalue below ``-threshold`` (N/mm) is confirmed by the energy itself, the
    second difference along the mode over ``PROBE_MM``, so that finite-difference
    noise at contacts cannot push a stable state. The push goes to the lower side.
    With friction, ``history`` is the step's (the springs' energy is then their stored
    elastic energy, a potential only while the contacts stick).
    """
    from scipy.linalg import LinAlgError, cho_factor, eigh

    free = np.ones(len(x), dtype=bool)
    free[np.asarray(kl.fixed, dtype=np.int64)] = False
    # a grip's nodes are held as if clamped here (their rows lack the force along the
    # grip): a conservative test, the constrained ring is at least as stable
    free[np.asarray(kl.slide_nodes, dtype=np.int64)] = False
    dofs = np.flatnonzero(np.repeat(free, 2))
    contacts = model.wall_contacts(x)
    history = model.friction_history(x, history)
    h = stiffness_matrix(model, x, kl, step_mm=STABILITY_STEP_MM, dofs=dofs, contacts=contacts,
                         history=history)
    try:
        # positive definite after the shift: no eigenvalue below -threshold (exact, and a
        # Cholesky factorisation is ~10 times cheaper than the lowest eigenpair)
        cho_factor(h + threshold * np.eye(len(h)), check_finite=False)
        return None
    except LinAlgError:
        pass
    w, v = eigh(h, subset_by_index=[0, 0])
    if w[0] >= -threshold:
        return None
    mode = np.zeros(x.size)
    mode[dofs] = v[:, 0]
    mode = mode.reshape(-1, 2) / np.abs(v[:, 0]).max()
    e0 = model.energy_and_forces(x, kl, contacts, history)[0]
    ep = model.energy_and_forces(x + PROBE_MM * mode, kl, contacts, history)[0]
    em = model.energy_and_forces(x - PROBE_MM * mode, kl, contacts, history)[0]
    if (ep + em - 2.0 * e0) / PROBE_MM**2 >= -threshold:
        return None
    return ESCAPE_AMPLITUDE_MM * (mode if ep < em else -mode)
