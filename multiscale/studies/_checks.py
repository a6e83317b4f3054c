"""Checks of single values of a study file; each error says ``key = value`` and the fix.

The messages are completed with the file and the table by
:func:`multiscale._validate.dataclass_from_mapping` (``FILE [bulk]: steps = 'ten': ...``).
"""

from __future__ import annotations

import math
import numbers

from multiscale.errors import ParameterError

__all__ = ["flag", "integer", "number", "number_list", "slug", "text"]


def _show(key: str, value: object) -> str:
    return f"{key} = {value!r}"


def integer(key: str, value: object, minimum: int, example: int) -> int:
    """``value`` if it is an integer >= ``minimum`` (TOML integers; true/false refused)."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise ParameterError(f"{_show(key, value)}: give an integer >= {minimum}, "
                             f"e.g. {key} = {example}")
    if value < minimum:
        raise ParameterError(f"{_show(key, value)}: must be >= {minimum}, "
                             f"e.g. {key} = {example}")
    return int(value)


def number(key: str, value: object, example: float, unit: str = "", minimum: float = 0.0,
           strict: bool = True) -> float:
    """``value`` as a float if it is finite and > ``minimum`` (>= with ``strict=False``)."""
    unit_text = f" {unit}" if unit else ""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ParameterError(f"{_show(key, value)}: give a number{unit_text}, "
                             f"e.g. {key} = {example!r}")
    value = float(value)
    ok = math.isfinite(value) and (value > minimum if strict else value >= minimum)
    if not ok:
        relation = ">" if strict else ">="
        raise ParameterError(f"{_show(key, value)}: must be finite and {relation} {minimum:g}"
                             f"{unit_text}, e.g. {key} = {example!r}")
    return value


def flag(key: str, value: object) -> bool:
    """``value`` if it is a TOML boolean."""
    if not isinstance(value, bool):
        raise ParameterError(f"{_show(key, value)}: give true or false (no quotes)")
    return value


def text(key: str, value: object, example: str, choices: tuple[str, ...] = ()) -> str:
    """``value`` if it is a non-empty string (one of ``choices`` when given)."""
    if not isinstance(value, str) or not value.strip():
        raise ParameterError(f"{_show(key, value)}: give a non-empty string in quotes, "
                             f"e.g. {key} = {example!r}")
    if choices and value not in choices:
        raise ParameterError(f"{_show(key, value)}: must be one of "
                             f"{', '.join(map(repr, choices))}")
    return value


def number_list(key: str, value: object, example: list, unit: str = "",
                length: int | None = None) -> tuple[float, ...]:
    """``value`` as a tuple of finite floats if it is a non-empty list of numbers
    (of ``length`` numbers when given).

    A bare number is refused (``pressures_mpa = 0.02`` would be a list of one by
    accident): the fix shows it in brackets.
    """
    unit_text = f" ({unit})" if unit else ""
    if isinstance(value, numbers.Real) and not isinstance(value, bool):
        fix = (f"even of one value: {key} = [{value!r}]" if length is None else
               f"of {length} numbers, e.g. {key} = {example!r}")
        raise ParameterError(f"{_show(key, value)}: give a list{unit_text}, {fix}")
    if not isinstance(value, (list, tuple)) or not value:
        raise ParameterError(f"{_show(key, value)}: give a non-empty list of numbers{unit_text},"
                             f" e.g. {key} = {example!r}")
    for v in value:
        if isinstance(v, bool) or not isinstance(v, numbers.Real) or not math.isfinite(v):
            raise ParameterError(f"{_show(key, value)}: every entry must be a finite number"
                                 f"{unit_text}, got {v!r}; e.g. {key} = {example!r}")
    if length is not None and len(value) != length:
        raise ParameterError(f"{_show(key, value)}: give {length} numbers{unit_text}, "
                             f"e.g. {key} = {example!r}")
    return tuple(float(v) for v in value)


def slug(name: str) -> str:
    """The directory name of a configuration: letters and digits kept, the rest ``_``,
    lower case (``"6 particles I"`` -> ``6_particles_i``)."""
    return "".join(ch if ch.isalnum() else "_" for ch in name).strip("_").lower()
