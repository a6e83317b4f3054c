"""JSON files: atomic writes, reads whose errors name the file and the fix."""

from __future__ import annotations

import json
from pathlib import Path

from multiscale.errors import ConfigError
from multiscale.io._atomic import write_atomic

__all__ = ["read_json", "write_json_atomic"]


def write_json_atomic(path: str | Path, data) -> Path:
    """Write ``data`` as JSON to ``path`` atomically (temporary file, then rename; mode 0644)."""

    def write(fh):
        json.dump(data, fh, indent=2)
        fh.write("\n")

    return write_atomic(path, write)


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
    except IsADirectoryError:
        raise ConfigError(f"{what} {str(path)!r} is a directory; give the JSON file "
                          f"(written with {how_to_make})") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ConfigError(f"{what} {str(path)!r} is not valid JSON: {exc}") from None
