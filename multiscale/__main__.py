"""``python -m multiscale`` runs the command-line tool."""

import sys

from multiscale.cli import main

sys.exit(main())
