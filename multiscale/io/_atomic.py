"""Atomic file writes: a temporary file beside the target, then a rename (mode 0644)."""

from __future__ import annotations

import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import IO

__all__ = ["write_atomic"]

FILE_MODE = 0o644


def write_atomic(path: str | Path, write: Callable[[IO[str]], None], newline: str | None = None
                 ) -> Path:
    """Write a text file through ``write(fh)`` so that ``path`` is never seen half written.

    The file gets mode 0644 (``tempfile.mkstemp`` would leave 0600), like files written with
    ``open``. A failure leaves the previous file, if any, untouched.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8", newline=newline) as fh:
            write(fh)
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp, FILE_MODE)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path
