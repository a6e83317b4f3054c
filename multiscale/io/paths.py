"""Output paths: checked before any work, written with a fallback, locked per run.

A command that writes checks its outputs first (:func:`check_output_dir`,
:func:`check_output_file`, :func:`check_stdout`), so that a path that cannot be
written is refused in one line before minutes of computing. A write that still
fails later (a full disk) goes through :func:`save_or_fallback`, which keeps what
was computed in a file next to the target, in the working directory or in the
temporary directory, and names that file in its error. :func:`output_lock` keeps
two runs from writing into one directory at once.
"""

from __future__ import annotations

import contextlib
import errno
import os
import stat
import sys
import tempfile
from collections.abc import Callable, Iterator
from pathlib import Path

from multiscale.errors import MultiscaleError

__all__ = [
    "OutputError",
    "check_output_dir",
    "check_output_file",
    "check_stdout",
    "output_lock",
    "save_or_fallback",
]

#: File systems that hold no files of ours: writing there fails or does something else
#: (a rename onto /dev/null would replace the device). /dev/shm is a real file system.
VIRTUAL_ROOTS = (Path("/proc"), Path("/sys"), Path("/dev"))
REAL_UNDER_VIRTUAL = (Path("/dev/shm"),)


class OutputError(MultiscaleError):
    """An output path cannot be written; the message names it and the fix."""


def _reason(exc: OSError) -> str:
    return exc.strerror or str(exc)


def _virtual_root(path: Path) -> Path | None:
    if any(path == real or real in path.parents for real in REAL_UNDER_VIRTUAL):
        return None
    for root in VIRTUAL_ROOTS:
        if path == root or root in path.parents:
            return root
    return None


def _refuse_virtual(path: Path, what: str, kind: str, example: str) -> Path:
    """``path`` made absolute; one under /proc, /sys or /dev is refused."""
    absolute = Path(os.path.abspath(path))
    root = _virtual_root(absolute)
    if root is not None:
        raise OutputError(f"{what} {str(path)!r} is under {root}, a virtual file system that "
                          f"holds no results; give a {kind} on disk, e.g. "
                          f"{str(Path('results') / (path.name or example))!r}")
    return absolute


def _nearest_existing(path: Path) -> Path:
    """``path`` itself or its nearest ancestor that exists."""
    for candidate in (path, *path.parents):
        if candidate.exists():
            return candidate
    return Path(path.anchor or ".")


def _probe_writable(directory: Path, what: str, target: Path) -> None:
    """Create and remove a file in ``directory`` (the only sure test, also as root)."""
    try:
        fd, name = tempfile.mkstemp(dir=directory, prefix=".multiscale-probe-")
    except OSError as exc:
        raise OutputError(f"{what} {str(target)!r} cannot be written: {str(directory)!r} is not "
                          f"writable ({_reason(exc)}); give a path in a writable directory"
                          ) from None
    os.close(fd)
    os.unlink(name)


def _check_ancestors(path: Path, what: str, target: Path) -> None:
    """``path`` does not exist: its nearest existing ancestor must be a writable directory."""
    ancestor = _nearest_existing(path.parent)
    if not ancestor.is_dir():
        raise OutputError(f"{what} {str(target)!r} cannot be created: {str(ancestor)!r} is a "
                          "file, not a directory; remove it or give another path")
    _probe_writable(ancestor, what, target)


def check_output_dir(path: str | Path, what: str = "--out") -> Path:
    """Refuse an output directory that cannot be written, before any work.

    ``path`` may exist (then it must be a writable directory) or not (then its
    nearest existing ancestor must be a writable directory). Nothing is created.
    ``what`` names the option in messages (``"--out"``).

    Raises
    ------
    OutputError
        Under /proc, /sys or /dev; an existing file; an unwritable parent.
    """
    path = Path(path)
    absolute = _refuse_virtual(path, what, "directory", "run")
    if path.exists():
        if not path.is_dir():
            raise OutputError(f"{what} {str(path)!r} is a file, but a directory is needed; "
                              "remove the file or give another directory")
        _probe_writable(path, what, path)
    else:
        _check_ancestors(absolute, what, path)
    return path


def check_output_file(path: str | Path, what: str = "--out") -> Path:
    """Refuse an output file that cannot be written, before any work.

    An existing ``path`` must be a regular file (not a directory or a device) in a
    writable directory; a new one needs a writable (or creatable) parent. Files are
    written atomically (a temporary file beside the target, then a rename), so it is
    the directory that must be writable. Nothing is created.

    Raises
    ------
    OutputError
    """
    path = Path(path)
    absolute = _refuse_virtual(path, what, "file", "out.json")
    if path.is_dir():
        raise OutputError(f"{what} {str(path)!r} is a directory, but a file is needed; give a "
                          f"file name, e.g. {str(path / ('out' + (path.suffix or '.json')))!r}")
    if path.exists():
        if not path.is_file():
            raise OutputError(f"{what} {str(path)!r} is not a regular file (a device or a "
                              "pipe); give a file on disk")
        _probe_writable(absolute.parent, what, path)
    else:
        _check_ancestors(absolute, what, path)
    return path


def check_stdout(stream=None) -> None:
    """Refuse standard output that cannot take any text (``> /dev/full``), before any work."""
    try:
        fd = (stream if stream is not None else sys.stdout).fileno()
        mode = os.fstat(fd)
    except (OSError, AttributeError, ValueError):
        return  # no real file descriptor (captured by a test, a notebook): nothing to check
    if not stat.S_ISCHR(mode.st_mode):
        return
    try:
        full = os.stat("/dev/full")
    except OSError:
        return
    if stat.S_ISCHR(full.st_mode) and mode.st_rdev == full.st_rdev:
        raise OutputError("standard output is /dev/full, which takes no output; redirect it "
                          "to a file (> FILE) or drop the redirection")


def _fallbacks(path: Path) -> Iterator[Path]:
    name = f"{path.stem}-unsaved-{os.getpid()}{path.suffix}"
    seen = set()
    for directory in (path.parent, Path.cwd(), Path(tempfile.gettempdir())):
        candidate = Path(os.path.abspath(directory / name))
        if candidate not in seen:
            seen.add(candidate)
            yield candidate


def save_or_fallback(path: str | Path, write: Callable[[Path], object], what: str) -> Path:
    """``write(path)``; if that fails, ``write`` to a fallback and raise naming it.

    Parameters
    ----------
    path : path
        The target the user asked for.
    write : callable
        Writes the result to the path it is given (e.g. ``record.to_json``).
    what : str
        What is being written ("the ramp"), for the message.

    Returns
    -------
    Path
        ``path``, when it was written.

    Raises
    ------
    OutputError
        The target could not be written. The message names the fallback the result
        was saved to (``NAME-unsaved-PID.EXT`` next to the target, in the working
        directory or in the temporary directory), or says that none could be.
    """
    path = Path(path)
    try:
        write(path)
        return path
    except OSError as exc:
        reason = _reason(exc)
    tried = []
    for candidate in _fallbacks(path):
        try:
            write(candidate)
        except OSError:
            tried.append(str(candidate))
            continue
        raise OutputError(f"could not write {what} to {str(path)!r} ({reason}); it was saved "
                          f"to {str(candidate)!r} instead: move it where it belongs") from None
    raise OutputError(f"could not write {what} to {str(path)!r} ({reason}) nor to "
                      f"{', '.join(map(repr, tried))}; nothing was saved: free some disk space "
                      "or give a writable path") from None


#: Descriptors of the locks this process holds; a forked child closes its copies.
_HELD_LOCKS: set[int] = set()
_AT_FORK = []


def _close_held_locks() -> None:
    for fd in list(_HELD_LOCKS):
        with contextlib.suppress(OSError):
            os.close(fd)
    _HELD_LOCKS.clear()


@contextlib.contextmanager
def output_lock(directory: str | Path, what: str = "run") -> Iterator[Path]:
    """Hold ``DIRECTORY/.lock`` (``fcntl.flock``) for the block; a second holder is refused.

    The lock dies with its process (the kernel releases it), so a killed run never
    leaves a stale lock. Forked children (worker processes) close their copy of the
    descriptor, so a lock never outlives the block in a worker. Where ``fcntl`` does
    not exist (Windows) nothing is locked.

    Raises
    ------
    OutputError
        Another process holds the lock: the message gives its process id.
    """
    directory = Path(directory)
    lock = directory / ".lock"
    try:
        import fcntl
    except ImportError:  # pragma: no cover - not on POSIX
        yield lock
        return
    if not _AT_FORK and hasattr(os, "register_at_fork"):
        os.register_at_fork(after_in_child=_close_held_locks)
        _AT_FORK.append(True)
    fd = os.open(lock, os.O_RDWR | os.O_CREAT | getattr(os, "O_CLOEXEC", 0), 0o644)
    _HELD_LOCKS.add(fd)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as exc:
            if exc.errno not in (errno.EWOULDBLOCK, errno.EACCES, errno.EAGAIN):
                raise
            holder = os.pread(fd, 32, 0).decode(errors="replace").strip() or "?"
            raise OutputError(f"another {what} (process {holder}) is writing into "
                              f"{str(directory)!r}; wait for it to finish (then the same command "
                              "reuses its results) or give another --out") from None
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        yield lock
    finally:
        _HELD_LOCKS.discard(fd)
        os.close(fd)
