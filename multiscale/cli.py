"""The ``multiscale`` command.

Every subcommand has ``--help``; data come out as JSON with ``--json``. An error
that the user caused (a bad value, a bad file) prints one line on stderr and
exits with status 2; ``--debug`` shows the traceback instead.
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

__all__ = ["main"]

EXIT_USAGE = 2


def _common() -> argparse.ArgumentParser:
    parent = argparse.ArgumentParser(add_help=False)
    parent.add_argument("--debug", action="store_true", default=argparse.SUPPRESS,
                        help="show tracebacks and debug logging")
    return parent


def build_parser() -> argparse.ArgumentParser:
    common = _common()
    parser = argparse.ArgumentParser(
        prog="multiscale",
        description="FEM-plus-DEM model of tessellated granular metamaterials "
                    "(Pashine et al., Extreme Mech. Lett. 2023). Units: mm, N, MPa.",
        parents=[common],
    )
    parser.add_argument("--version", action="version", version=f"multiscale {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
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


def main(argv: list[str] | None = None) -> int:
    """Entry point; returns the exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    debug = getattr(args, "debug", False)
    logging.basicConfig(level=logging.DEBUG if debug else logging.WARNING,
                        format="%(levelname)s %(name)s: %(message)s")
    try:
        return args.func(args)
    except MultiscaleError as exc:
        if debug:
            raise
        print(f"multiscale: error: {' '.join(str(exc).split())}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print("multiscale: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # the reader (e.g. `| head`) went away: not an error of ours
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
