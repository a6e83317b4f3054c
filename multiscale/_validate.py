"""Checks of single parameter values, shared by the public constructors."""

from __future__ import annotations

import math
import numbers

import numpy as np

from multiscale.errors import ParameterError

__all__ = [
    "disk_arrays",
    "finite_number",
    "integer_at_least",
    "nonnegative_length",
    "positive",
    "positive_length",
]


def finite_number(name: str, value: object, error: type[ParameterError] = ParameterError) -> float:
    """Return ``value`` as a float, or raise if it is not a finite real number."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise error(f"{name} must be a real number, got {value!r}")
    value = float(value)
    if not math.isfinite(value):
        raise error(f"{name} must be finite, got {value!r}")
    return value


def positive(
    name: str, value: object, unit: str = "", error: type[ParameterError] = ParameterError
) -> float:
    """Return ``value`` as a float, or raise unless it is finite and > 0.

    ``unit`` ("mm", "N", "MPa", "N/mm", "N mm/rad"; empty for a pure number) is named in
    the message, e.g. ``k_pp must be > 0 N/mm, got -1.0``.
    """
    value = finite_number(name, value, error)
    if value <= 0.0:
        unit_text = f" {unit}" if unit else ""
        raise error(f"{name} must be > 0{unit_text}, got {value!r}")
    return value


def positive_length(
    name: str, value: object, error: type[ParameterError] = ParameterError
) -> float:
    """Return ``value`` (mm) as a float, or raise unless it is finite and > 0."""
    value = finite_number(name, value, error)
    if value <= 0.0:
        raise error(f"{name} must be a positive length in mm, got {value!r}")
    return value


def nonnegative_length(
    name: str, value: object, error: type[ParameterError] = ParameterError
) -> float:
    """Return ``value`` (mm) as a float, or raise unless it is finite and >= 0."""
    value = finite_number(name, value, error)
    if value < 0.0:
        raise error(f"{name} must be a length >= 0 mm, got {value!r}")
    return value


def integer_at_least(
    name: str, value: object, minimum: int, error: type[ParameterError] = ParameterError
) -> int:
    """Return ``value`` as an int, or raise unless it is an integer >= ``minimum``."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        if isinstance(value, float) and value.is_integer():
            value = int(value)
        else:
            raise error(f"{name} must be an integer >= {minimum}, got {value!r}")
    value = int(value)
    if value < minimum:
        raise error(f"{name} must be an integer >= {minimum}, got {value}")
    return value


def dataclass_from_mapping(cls, data, source: str, error: type[Exception] | None = None,
                           noun: str = "key"):
    """``cls(**data)`` for a dataclass, with errors that name ``source`` and the valid keys.

    Unknown keys and invalid values raise ``error`` (default
    :class:`multiscale.errors.ConfigError`).
    """
    from dataclasses import fields

    from multiscale.errors import ConfigError

    error = error or ConfigError
    if not isinstance(data, dict):
        raise error(f"{source}: expected a JSON object or TOML table, got {type(data).__name__}")
    known = {f.name for f in fields(cls)}
    unknown = sorted(set(data) - known)
    if unknown:
        raise error(f"{source}: unknown {noun}(s) {', '.join(map(repr, unknown))}; valid "
                    f"{noun}s are {', '.join(sorted(known))}")
    try:
        return cls(**data)
    except ParameterError as exc:
        if isinstance(exc, error):
            raise
        raise error(f"{source}: {exc}") from None


def disk_arrays(centres_mm, diameters_mm,
                error: type[ParameterError] = ParameterError) -> tuple[np.ndarray, np.ndarray]:
    """Disks given by their centres and diameters: ``(centres (n, 2), diameters (n,))`` as
    float arrays, or raise unless there is one diameter per centre, all finite, the
    diameters > 0 mm."""
    centres = np.asarray(centres_mm, dtype=float).reshape(-1, 2)
    diameters = np.asarray(diameters_mm, dtype=float).reshape(-1)
    if len(centres) != len(diameters):
        raise error(f"need one diameter per centre, got {len(diameters)} diameters for "
                    f"{len(centres)} centres")
    if not (np.all(np.isfinite(centres)) and np.all(np.isfinite(diameters))):
        raise error(f"disk centres and diameters must be finite numbers, got centres "
                    f"{centres.tolist()} and diameters {diameters.tolist()}")
    if np.any(diameters <= 0.0):
        raise error(f"disk diameters must be > 0 mm, got {diameters.tolist()}")
    return centres, diameters
