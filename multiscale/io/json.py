"""Reading and writing JSON files: atomic writes, errors that name the file and the fix."""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path

from multiscale.errors import ConfigError

__all__ = ["read_json", "write_json_atomic"]


def write_json_atomic(path: str | Path, data) -> Path:
    """Write ``data`` as JSON to ``path`` atomically (temporary file, then rename)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            json.dump(data, fh, indent=2)
            fh.write("\n")
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def read_json(path: str | Path, what: str, how_to_make: str):
    """The contents of a JSON file; a missing or malformed one raises :class:`ConfigError`.

    ``what`` names the file in messages ("calibration file"), ``how_to_make`` says
    how to write one ("'multiscale calibrate --out FILE'").
    """
    path = Path(path)
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ConfigError(f"{what} {str(path)!r} does not exist; write one with "
                          f"{how_to_make}") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ConfigError(f"{what} {str(path)!r} is not valid JSON: {exc}") from None
