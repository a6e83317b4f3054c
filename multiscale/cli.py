"""The ``multiscale`` command.

Every subcommand has ``--help``; data come out as JSON with ``--json``. An error
that the user caused (a bad value, a bad file, an output that cannot be written)
prints one line on stderr and exits with status 2; ``--debug`` shows the
traceback instead.

Global flags, before or after the subcommand: ``--progress`` / ``--no-progress``
(progress bars; on by default when stderr is a terminal) and ``--quiet`` (no bars
and no start message). Every command finds them resolved as ``args.progress``
and ``args.quiet`` (booleans).
"""

from __future__ import annotations

import argparse
import importlib
import logging
import os
import pkgutil
import sys

from multiscale import __version__
from multiscale.errors import MultiscaleError
from multiscale.io.paths import check_stdout

__all__ = ["main"]

EXIT_USAGE = 2

#: Flags of every command; a command that defines one of them again gets the global one.
GLOBAL_FLAGS = frozenset({"--debug", "--progress", "--no-progress", "--quiet", "-q"})


class _CommandParser(argparse.ArgumentParser):
    """A subcommand's parser: redefining a global flag keeps the global one."""

    def add_argument(self, *names, **kwargs):
        try:
            return super().add_argument(*names, **kwargs)
        except argparse.ArgumentError:
            if names and set(names) <= GLOBAL_FLAGS:
                return None
            raise


def _common() -> argparse.ArgumentParser:
    # SUPPRESS: a flag given before the subcommand is not reset by the subcommand's parser
    parent = argparse.ArgumentParser(add_help=False)
    parent.add_argument("--debug", action="store_true", default=argparse.SUPPRESS,
                        help="show tracebacks and debug logging")
    parent.add_argument("--progress", action="store_true", default=argparse.SUPPRESS,
                        help="show progress bars (the default when stderr is a terminal)")
    parent.add_argument("--no-progress", action="store_true", default=argparse.SUPPRESS,
                        help="no progress bars")
    parent.add_argument("-q", "--quiet", action="store_true", default=argparse.SUPPRESS,
                        help="no progress bars and no start message")
    return parent


def resolve_global_flags(args, stderr=None) -> None:
    """Set ``args.progress`` and ``args.quiet`` (booleans) from the global flags.

    Progress bars are drawn with ``--progress``, or when stderr is a terminal; never
    with ``--no-progress`` or ``--quiet``.
    """
    stderr = sys.stderr if stderr is None else stderr
    args.quiet = bool(getattr(args, "quiet", False))
    if args.quiet or getattr(args, "no_progress", False):
        args.progress = False
    else:
        terminal = bool(getattr(stderr, "isatty", lambda: False)())
        args.progress = bool(getattr(args, "progress", False)) or terminal


def build_parser() -> argparse.ArgumentParser:
    common = _common()
    parser = argparse.ArgumentParser(
        prog="multiscale",
        description="FEM-plus-DEM model of tessellated granular metamaterials "
                    "(Pashine et al., Extreme Mech. Lett. 2023). Units: mm, N, MPa.",
        parents=[common],
    )
    parser.add_argument("--version", action="version", version=f"multiscale {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True,
                                parser_class=_CommandParser)
    for module in _command_modules():
        module.register(sub, common)
    return parser


def _command_modules():
    """The modules of :mod:`multiscale.commands`, each with ``register(subparsers, common)``."""
    import multiscale.commands as package

    names = [m.name for m in pkgutil.iter_modules(package.__path__) if not m.name.startswith("_")]
    order = {name: i for i, name in enumerate(package.ORDER)}
    names.sort(key=lambda n: (order.get(n, len(order)), n))
    return [importlib.import_module(f"multiscale.commands.{name}") for name in names]


def _error(message: str) -> int:
    print(f"multiscale: error: {' '.join(str(message).split())}", file=sys.stderr)
    return EXIT_USAGE


def _drop_stdout() -> None:
    """Point stdout at /dev/null, so that the interpreter's last flush cannot fail again."""
    try:
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
    except (AttributeError, OSError, ValueError):  # stdout without a descriptor (tests)
        pass


def _write_error(exc: OSError) -> str:
    if exc.filename:
        return (f"input/output error on {str(exc.filename)!r}: {exc.strerror or exc}; free "
                "some space or give another path (files written before it are kept)")
    return (f"cannot write the output: {exc.strerror or exc} (standard output?); redirect it "
            "to a file with space, or use --out")


def main(argv: list[str] | None = None) -> int:
    """Entry point; returns the exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    debug = getattr(args, "debug", False)
    resolve_global_flags(args)
    logging.basicConfig(level=logging.DEBUG if debug else logging.WARNING,
                        format="%(levelname)s %(name)s: %(message)s")
    try:
        check_stdout()
        status = args.func(args)
        sys.stdout.flush()
        return status
    except MultiscaleError as exc:
        if debug:
            raise
        return _error(str(exc))
    except KeyboardInterrupt:
        print("multiscale: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # the reader (e.g. `| head`) went away: not an error of ours
        _drop_stdout()
        return 0
    except OSError as exc:  # a write failed after the checks (a full disk, stdout)
        if debug:
            raise
        if not exc.filename:
            _drop_stdout()
        return _error(_write_error(exc))


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
