"""CSV files: columns of numbers (curves, tables), written atomically and read back."""

from __future__ import annotations

import csv
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from multiscale.errors import ConfigError
from multiscale.io._atomic import write_atomic

__all__ = ["read_csv", "write_csv", "write_csv_rows"]


def _cell(value):
    """A CSV cell: integers and booleans as integers, floats as their exact ``repr``."""
    if isinstance(value, (bool, np.bool_, int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        return repr(float(value))
    return value


def write_csv(path: str | Path, columns: Mapping[str, Sequence]) -> Path:
    """Write equal-length ``columns`` (name -> values) with a header row, atomically."""
    names = list(columns)
    lengths = {len(columns[k]) for k in names}
    if len(lengths) > 1:
        raise ValueError(f"CSV columns of different lengths: {sorted(lengths)}")
    n = lengths.pop() if lengths else 0

    def write(fh):
        w = csv.writer(fh)
        w.writerow(names)
        for i in range(n):
            w.writerow([_cell(columns[k][i]) for k in names])

    return write_atomic(path, write, newline="")


def write_csv_rows(path: str | Path, rows: Sequence[Mapping]) -> Path:
    """Write one row per mapping, the columns those of the first row, atomically."""
    names = list(rows[0]) if rows else []
    return write_csv(path, {k: [r[k] for r in rows] for k in names})


def read_csv(path: str | Path) -> dict[str, np.ndarray]:
    """A CSV of numbers back as float arrays by column (the exact values written)."""
    path = Path(path)
    try:
        with path.open(encoding="utf-8", newline="") as fh:
            rows = list(csv.reader(fh))
    except FileNotFoundError:
        raise ConfigError(f"CSV file {str(path)!r} does not exist") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(f"CSV file {str(path)!r} cannot be read: {exc}") from None
    if not rows:
        raise ConfigError(f"CSV file {str(path)!r} is empty; expected a header row")
    try:
        out = {name: np.array([float(r[i]) for r in rows[1:]]) for i, name in enumerate(rows[0])}
    except (ValueError, IndexError) as exc:
        raise ConfigError(f"CSV file {str(path)!r} is malformed: {exc}") from None
    return out
