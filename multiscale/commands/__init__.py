"""Subcommands of the ``multiscale`` command, one module each.

Each module defines ``register(subparsers, common)``, which adds its parser(s)
with ``parents=[common]`` and sets ``func`` to a function ``args -> exit status``.
The CLI finds the modules here by themselves; ``ORDER`` fixes their order in
``--help`` (modules not listed come after, alphabetically).
"""

ORDER = ("run", "geometry", "enumerate", "show", "bulk", "shear", "study", "contact",
         "calibrate", "export")
