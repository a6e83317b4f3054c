r"""Shear strain of the cavity from the affine map that best takes its start to now.

The paper's :math:`\gamma = (a - b)/(\sqrt2 r_0)` reads the strain from the fitted
ellipse and assumes a circular cavity when the shear starts. After a bulk ramp
the cavity is already elliptical (and its axes may turn under shear), so the
difference of axes can shrink while the cavity shears. Instead:

1. fit by least squares the affine map :math:`x = F X + c` from the cavity
   nodes :math:`X` at the start of the shear to the nodes :math:`x` now;
2. take the strain :math:`\varepsilon = U - I` with :math:`U = \sqrt{F^T F}` the right
   stretch of the polar decomposition :math:`F = R U` (the Biot strain; to first
   order :math:`\mathrm{sym}(F) - I`) and its deviator
   :math:`\mathrm{dev}\,\varepsilon = \varepsilon - \tfrac12 \mathrm{tr}(\varepsilon) I`;
3. :math:`\gamma = \lVert \mathrm{dev}\,\varepsilon \rVert_F
   = \sqrt{2 ((\varepsilon_{xx} - \varepsilon_{yy})/2)^2 + 2\varepsilon_{xy}^2}
   = (\lambda_1 - \lambda_2)/\sqrt2`, with :math:`\lambda_{1,2}` the principal stretches.

For a circular start of radius :math:`r_0` the fitted ellipse has semi-axes
:math:`r_0\lambda_{1,2}`, so this is the paper's :math:`(a - b)/(\sqrt2 r_0)`
exactly, for any affine map (simple shear: :math:`\gamma = \gamma_s/\sqrt2`;
``docs/measure.md``). Unlike the ellipse it does not depend on the shape at the
start (the map is fitted between two states, so an elliptical start is as good as
a circle), and it is exactly blind to rigid rotations (:math:`U` does not see
:math:`R`): the sheared ring turns by tens of degrees about its fixed cell, and
:math:`\mathrm{sym}(F) - I` would then shrink like :math:`\cos\theta`.

The signed strain (:func:`signed_shear_strain`) is the component of
:math:`\mathrm{dev}\,\varepsilon` along a unit deviatoric direction
:math:`D` (:math:`\gamma_\pm = \mathrm{dev}\,\varepsilon : D`), by default the
direction of the first step with a measurable strain: a cavity that shears back
(a reversal, a snap through) shows a falling :math:`\gamma_\pm`, where the norm
would keep rising.
"""

from __future__ import annotations

import numpy as np

from multiscale.errors import ParameterError
from multiscale.measure._checks import finite_array

__all__ = ["affine_fit", "affine_shear_strain", "deviatoric_strain", "right_stretch",
           "signed_shear_strain"]


def affine_fit(reference, current) -> tuple[np.ndarray, np.ndarray]:
    """The least-squares affine map ``current ~ reference @ F.T + c``.

    Parameters
    ----------
    reference, current : (n, 2) arrays
        The same points (mm) at the start and now; at least 3, not collinear.

    Returns
    -------
    F : (2, 2) array
        The deformation gradient.
    c : (2,) array
        The translation, mm.
    """
    ref = finite_array("reference", reference, ndim=2)
    cur = finite_array("current", current, ndim=2)
    if ref.shape != cur.shape or ref.shape[1] != 2:
        raise ParameterError(f"reference and current must be the same (n, 2) points, got "
                             f"{ref.shape} and {cur.shape}")
    if len(ref) < 3:
        raise ParameterError(f"an affine fit needs at least 3 points, got {len(ref)}")
    mean_ref, mean_cur = ref.mean(axis=0), cur.mean(axis=0)
    dx, dy = ref - mean_ref, cur - mean_cur
    gram = dx.T @ dx
    if np.linalg.cond(gram) > 1e12:
        raise ParameterError("the reference points are collinear; no affine map is defined")
    f = np.linalg.solve(gram, dx.T @ dy).T
    return f, mean_cur - f @ mean_ref


def right_stretch(f) -> np.ndarray:
    r"""The right stretch :math:`U = \sqrt{F^T F}` of one (2, 2) or many (S, 2, 2) maps."""
    f = np.asarray(f, dtype=float)
    _, s, vt = np.linalg.svd(f)
    return np.swapaxes(vt, -1, -2) @ (s[..., :, None] * vt)


def deviatoric_strain(f) -> np.ndarray:
    r""":math:`\mathrm{dev}(U - I)` of one (2, 2) or many (S, 2, 2) maps (:func:`right_stretch`)."""
    eps = right_stretch(f) - np.eye(2)
    half_trace = 0.5 * (eps[..., 0, 0] + eps[..., 1, 1])
    return eps - half_trace[..., None, None] * np.eye(2)


def _maps(states, loop):
    states = np.asarray(states, dtype=float)
    idx = np.arange(states.shape[1]) if loop is None else np.asarray(list(loop))
    ref = states[0][idx]
    return np.array([affine_fit(ref, s[idx])[0] for s in states])


def affine_shear_strain(states, loop=None) -> np.ndarray:
    r""":math:`\lVert\mathrm{dev}\,\varepsilon\rVert_F` of every state against the first.

    Parameters
    ----------
    states : (S, n, 2) array
        Point positions (mm) along a ramp; the first is the reference.
    loop : sequence of int, optional
        The points to use (the cavity's nodes); default all.

    Returns
    -------
    (S,) array, >= 0; 0 for the first state.
    """
    dev = deviatoric_strain(_maps(states, loop))
    return np.sqrt(np.sum(dev**2, axis=(-1, -2)))


def signed_shear_strain(states, loop=None, direction=None,
                        min_strain: float = 1e-9) -> tuple[np.ndarray, np.ndarray]:
    r"""The deviatoric strain along one direction, :math:`\mathrm{dev}\,\varepsilon : D`.

    Parameters
    ----------
    states, loop
        As in :func:`affine_shear_strain`.
    direction : (2, 2) array, optional
        A direction (its symmetric deviatoric part, normalised, is used). Default:
        that of the first state whose strain norm exceeds ``min_strain``.

    Returns
    -------
    strain : (S,) array
        Signed; equal to :func:`affine_shear_strain` while the cavity shears
        along ``direction``.
    direction : (2, 2) array
        The unit direction used (zeros if no state strained).
    """
    dev = deviatoric_strain(_maps(states, loop))
    norms = np.sqrt(np.sum(dev**2, axis=(-1, -2)))
    if direction is None:
        first = np.flatnonzero(norms > min_strain)
        if not len(first):
            return np.zeros(len(dev)), np.zeros((2, 2))
        d = dev[first[0]]
    else:
        d = np.asarray(direction, dtype=float)
        d = 0.5 * (d + d.T) - 0.5 * np.trace(d) * np.eye(2)
    norm = np.sqrt(np.sum(d**2))
    if norm == 0.0:
        raise ParameterError("the shear direction has no deviatoric part")
    d = d / norm
    return np.sum(dev * d, axis=(-1, -2)), d
