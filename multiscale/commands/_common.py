"""What every command shares: the start message and progress bars.

The global flags (``--progress``, ``--no-progress``, ``--quiet``) are resolved by
:func:`multiscale.cli.main` into two attributes of every command's ``args``:
``args.progress`` (bool: draw progress bars) and ``args.quiet`` (bool: no start
message, no bars).
"""

from __future__ import annotations

import math
import sys

__all__ = ["format_duration", "progress_bar", "start_message"]


def format_duration(seconds: float) -> str:
    """A rough duration for a person: ``"under a second"``, ``"about 40 s"``, ``"about 3 h"``."""
    if not math.isfinite(seconds):
        return "an unbounded time"
    if seconds < 1.0:
        return "under a second"
    for unit, size in (("years", 365.25 * 86400), ("days", 86400), ("h", 3600), ("min", 60)):
        if seconds >= 1.5 * size:
            return f"about {seconds / size:.2g} {unit}".replace("e+", "e")
    return f"about {seconds:.2g} s"


def start_message(args, text: str, seconds: float | None = None) -> None:
    """One line on stderr saying what will run and roughly how long (not with ``--quiet``).

    ``text`` says what runs; ``seconds`` is the rough estimate, shown as
    ``"; about 3 min"``.
    """
    if getattr(args, "quiet", False):
        return
    command = getattr(args, "command", None) or "multiscale"
    tail = "" if seconds is None else f"; {format_duration(seconds)}"
    print(f"multiscale {command}: {text}{tail}", file=sys.stderr, flush=True)


def progress_bar(args, total: int | None = None, desc: str | None = None, unit: str = "it",
                 **kwargs):
    """A tqdm bar on stderr, drawn only when ``args.progress`` is true.

    Extra keyword arguments go to :class:`tqdm.tqdm` (``initial``, ``leave``, ...).
    """
    from tqdm import tqdm

    return tqdm(total=total, desc=desc, unit=unit, file=sys.stderr, dynamic_ncols=True,
                disable=not getattr(args, "progress", False), **kwargs)
