"""The exceptions of the package.

Every error that a user can cause by what they give the package (a parameter,
a file, a command-line option) is a :class:`MultiscaleError`. Its message names
the offending value and what would be valid, so that the command-line tool can
print it as one line.
"""

from __future__ import annotations

__all__ = [
    "ConfigError",
    "ConvergenceError",
    "GeometryError",
    "MultiscaleError",
    "ParameterError",
    "RingCollapseError",
]


class MultiscaleError(Exception):
    """Base class of the package's own errors."""


class ParameterError(MultiscaleError, ValueError):
    """A parameter has a value outside its valid range."""


class GeometryError(ParameterError):
    """A geometry cannot be built from the given parameters or vertices."""


class ConfigError(MultiscaleError):
    """A configuration or input file is missing, unreadable or malformed."""


class ConvergenceError(MultiscaleError, RuntimeError):
    """An iterative solver did not reach its tolerance."""


class RingCollapseError(MultiscaleError, RuntimeError):
    """The ring reached a state that cannot exist: walls through walls or disks.

    The message names the load step, the cell (or walls, or disk) and the load.
    """
