"""Checks of array arguments shared by the measurement functions."""

from __future__ import annotations

import numpy as np

from multiscale._validate import finite_number
from multiscale.errors import ParameterError

__all__ = ["finite_array", "positive_scalar", "same_length"]


def finite_array(name: str, values, ndim: int | None = 1, min_size: int = 0) -> np.ndarray:
    """``values`` as a float array, or raise if it holds NaN/inf or has the wrong shape."""
    try:
        array = np.asarray(values, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ParameterError(f"{name} must be an array of real numbers, got {values!r}") from exc
    if ndim is not None and array.ndim != ndim:
        raise ParameterError(
            f"{name} must be a {ndim}-D array, got shape {array.shape}"
        )
    bad = ~np.isfinite(array)
    if bad.any():
        where = np.argwhere(bad)[0]
        raise ParameterError(
            f"{name} must be finite, got {array[tuple(where)]!r} at index {tuple(where.tolist())}"
        )
    if array.size < min_size:
        raise ParameterError(f"{name} needs at least {min_size} values, got {array.size}")
    return array


def positive_scalar(name: str, value, unit: str = "") -> float:
    """``value`` as a float, or raise unless it is finite and > 0."""
    value = finite_number(name, value)
    if value <= 0.0:
        suffix = f" {unit}" if unit else ""
        raise ParameterError(f"{name} must be > 0{suffix}, got {value!r}")
    return value


def same_length(**arrays: np.ndarray) -> int:
    """The common length of 1-D arrays, or raise naming each length."""
    lengths = {name: len(a) for name, a in arrays.items()}
    if len(set(lengths.values())) > 1:
        listed = ", ".join(f"{name}: {n}" for name, n in lengths.items())
        raise ParameterError(f"arrays must have one value per step; got lengths {listed}")
    return next(iter(lengths.values()))
