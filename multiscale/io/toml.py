"""TOML files (configurations, study files): reads whose errors name the file and the fix."""

from __future__ import annotations

import tomllib
from pathlib import Path

from multiscale.errors import ConfigError

__all__ = ["read_toml"]


def read_toml(path: str | Path, what: str = "config file") -> dict:
    """The contents of a TOML file as a dict.

    Raises
    ------
    ConfigError
        if the file is missing, unreadable or not valid TOML; ``what`` names it.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ConfigError(f"{what} {str(path)!r} does not exist; give the path of a "
                          "TOML file") from None
    except IsADirectoryError:
        raise ConfigError(f"{what} {str(path)!r} is a directory; give a TOML file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(f"{what} {str(path)!r} cannot be read: {exc}") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{what} {str(path)!r} is not valid TOML: {exc}") from None
