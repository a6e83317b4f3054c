"""Compare a result with its golden copy and say where they first differ.

The golden side decides what is checked: every key of a golden mapping must be in
the result with an equal value, and every golden list must have the result's length
with equal items; keys that only the result has (new fields) are ignored. Leaves:

- numbers: with ``rtol=0`` exactly equal (``==``; NaN equals NaN), else
  ``|a - g| <= rtol * max(|a|, |g|, floor)``. ``floor`` is ``1e-3`` times the largest
  magnitude of the value's column (the sibling values of a list of numbers, or the
  same key across a list of mappings, or a CSV column) and zero for a lone number:
  a value at round-off level against its column (below 1e-12 of the column's largest
  for ``rtol = 1e-9``, e.g. a strain of -8e-17 where the others are 0.05) is taken as
  zero noise instead of being compared relatively. Booleans and integers compare
  exactly whatever ``rtol``;
- strings and None: equal.

Stdlib only: ``make_golden.py`` loads this module by path, beside any checkout of the
package.
"""

from __future__ import annotations

import csv
import json
import math
import re
from numbers import Real
from pathlib import Path

__all__ = ["first_difference", "assert_same", "read_csv_columns", "load_golden",
           "dump_golden", "summary_lines", "summary_difference"]

# a column's values below this fraction of its largest magnitude count as zero noise,
# in units of rtol (rtol = 1e-9 -> 1e-12 of the column's largest value)
FLOOR_FRACTION = 1e-3


def _is_number(x) -> bool:
    return isinstance(x, Real) and not isinstance(x, bool)


def _column_scale(values) -> float:
    finite = [abs(float(v)) for v in values if _is_number(v) and math.isfinite(v)]
    return max(finite, default=0.0)


def _scales(items: list) -> tuple[float, dict]:
    """The scale of a list of numbers, and per key of a list of mappings."""
    scale = _column_scale(items)
    keys: dict = {}
    for item in items:
        if isinstance(item, dict):
            for k, v in item.items():
                if _is_number(v) and math.isfinite(v):
                    keys[k] = max(keys.get(k, 0.0), abs(float(v)))
    return scale, keys


def _number_difference(golden, actual, rtol: float, scale: float, atol: float = 0.0) -> bool:
    """True when the two numbers differ beyond the tolerance."""
    if isinstance(golden, int) and isinstance(actual, int):
        return golden != actual
    g, a = float(golden), float(actual)
    if math.isnan(g) or math.isnan(a):
        return not (math.isnan(g) and math.isnan(a))
    if rtol == 0.0 or math.isinf(g) or math.isinf(a):
        return g != a
    bound = max(rtol * max(abs(a), abs(g), FLOOR_FRACTION * scale), atol)
    return abs(a - g) > bound


def _show(value) -> str:
    text = json.dumps(value) if not isinstance(value, float) else repr(value)
    return text if len(text) <= 200 else text[:200] + "..."


def first_difference(golden, actual, rtol: float = 0.0, path: str = "$",
                     scale: float = 0.0, atol: float = 0.0) -> str | None:
    """The first place where ``actual`` does not reproduce ``golden``, or None.

    Parameters
    ----------
    golden, actual
        nested dicts, lists and leaves (numbers, strings, booleans, None), as read
        from JSON.
    rtol
        relative tolerance of numbers; 0 means exact equality (bitwise for floats).
    path
        where ``golden`` sits (for the message), JSONPath-like: ``$.steps[3].strain``.
    scale
        largest magnitude of the column ``golden`` belongs to (see the module docstring).
    atol
        absolute tolerance of numbers (with ``rtol > 0``): differences below it pass.

    Returns
    -------
    str or None
        ``"$.steps[3].strain: golden 0.05 != actual 0.0500001 (rtol 1e-09)"`` and the
        like, or None when every golden value is reproduced.
    """
    if isinstance(golden, dict):
        if not isinstance(actual, dict):
            return f"{path}: golden is a mapping, actual is {_show(actual)}"
        for key, value in golden.items():
            if key not in actual:
                return f"{path}: key {key!r} missing (golden {_show(value)})"
            found = first_difference(value, actual[key], rtol, f"{path}.{key}",
                                     scale if _is_number(value) else 0.0, atol)
            if found:
                return found
        return None
    if isinstance(golden, list):
        if not isinstance(actual, list | tuple):
            return f"{path}: golden is a list, actual is {_show(actual)}"
        if len(golden) != len(actual):
            return f"{path}: golden has {len(golden)} items, actual {len(actual)}"
        col, keys = _scales(golden)
        for i, (g, a) in enumerate(zip(golden, actual, strict=True)):
            where = f"{path}[{i}]"
            if isinstance(g, dict) and isinstance(a, dict):
                for key, value in g.items():
                    if key not in a:
                        return f"{where}: key {key!r} missing (golden {_show(value)})"
                    found = first_difference(value, a[key], rtol, f"{where}.{key}",
                                             keys.get(key, 0.0), atol)
                    if found:
                        return found
                continue
            found = first_difference(g, a, rtol, where, col, atol)
            if found:
                return found
        return None
    if _is_number(golden):
        if not _is_number(actual):
            return f"{path}: golden {_show(golden)}, actual {_show(actual)} is not a number"
        if _number_difference(golden, actual, rtol, scale, atol):
            how = "exact" if rtol == 0.0 else f"rtol {rtol:g}, atol {atol:g}"
            rel = ""
            if math.isfinite(golden) and golden != 0 and math.isfinite(actual):
                rel = f", relative difference {abs(actual - golden) / abs(golden):.3g}"
            return f"{path}: golden {golden!r} != actual {actual!r} ({how}{rel})"
        return None
    if type(golden) is not type(actual) or golden != actual:
        return f"{path}: golden {_show(golden)} != actual {_show(actual)}"
    return None


def assert_same(golden, actual, rtol: float = 0.0, what: str = "result",
                atol: float = 0.0) -> None:
    """Raise AssertionError naming the first difference (see :func:`first_difference`)."""
    found = first_difference(golden, actual, rtol, atol=atol)
    if found:
        raise AssertionError(f"{what} differs from its golden copy: {found}")


def _cell(text: str):
    try:
        return int(text)
    except ValueError:
        pass
    try:
        return float(text)
    except ValueError:
        return text


def read_csv_columns(path) -> dict:
    """A CSV file as ``{column: [values]}``, numbers parsed (int, else float), text kept."""
    with Path(path).open(encoding="utf-8", newline="") as fh:
        rows = list(csv.reader(fh))
    header, body = rows[0], rows[1:]
    return {name: [_cell(row[j]) for row in body] for j, name in enumerate(header)}


def load_golden(path) -> dict:
    return json.loads(Path(path).read_text(encoding="utf-8"))


_FLAT_LIST = re.compile(r"\[([^\[\]{}\"]*)\]")


def dump_golden(path, data) -> None:
    """Write golden data as JSON (floats as their exact repr), sorted for stable diffs,
    a list of plain values on one line."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    text = json.dumps(data, indent=1, sort_keys=True, allow_nan=True)
    text = _FLAT_LIST.sub(lambda m: "[" + " ".join(m.group(1).split()) + "]", text)
    path.write_text(text + "\n", encoding="utf-8")


_TOKEN = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?|[^\W\d]+")


def summary_lines(text: str) -> list[tuple[str, list]]:
    """The lines of a study's ``summary.md`` as ``(line, tokens)``: numbers (floats, as
    printed) and words; blank lines, table rules, the timing line and the list of files
    (the layout, not a result) left out."""
    out = []
    for line in text.splitlines():
        line = line.strip()
        if (not line or line.startswith("Computed in") or line.startswith("Files:")
                or re.fullmatch(r"[|\-: ]+", line)):
            continue
        tokens = [float(t) if t[0] in "+-.0123456789" else t for t in _TOKEN.findall(line)]
        out.append((line, tokens))
    return out


def summary_difference(stored: str, actual: str) -> str | None:
    """The first line where ``actual`` (a rerun's summary.md) does not print the numbers
    and words of ``stored``, or None. The timing line ("Computed in ... s") and the list
    of files are skipped; lines the rerun adds after the stored ones (a new closing
    section, such as the realisations and their seeds) are new output, like new fields
    of a golden record, and do not count."""
    old, new = summary_lines(stored), summary_lines(actual)
    for i, ((line, tokens), (new_line, new_tokens)) in enumerate(zip(old, new, strict=False)):
        if tokens != new_tokens:
            return f"summary line {i + 1}: stored {line!r} != rerun {new_line!r}"
    if len(new) < len(old):
        return f"summary has {len(old)} lines stored, {len(new)} in the rerun"
    return None
