"""Subcommands of the ``multiscale`` command, one module each.

Each module defines ``register(subparsers, common)``, which adds its parser(s)
with ``parents=[common]`` and sets ``func`` to a function ``args -> exit status``.
The CLI finds the modules here by themselves; ``ORDER`` fixes their order in
``--help`` (modules not listed come after, alphabetically).

Every command gets the global flags from ``common`` (``--debug``, ``--progress``,
``--no-progress``, ``--quiet``), resolved into ``args.progress`` and ``args.quiet``
(booleans; a command that adds ``--progress`` again keeps the global one). A
command that writes checks its outputs first (:mod:`multiscale.io.paths`), then
says what it will run and roughly how long (:func:`._common.start_message`).
"""

ORDER = ("run", "geometry", "enumerate", "fit_cell", "show", "bulk", "shear", "study", "contact",
         "calibrate", "validate", "export")
