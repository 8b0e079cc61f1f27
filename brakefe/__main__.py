"""``python -m brakefe``: the command-line interface."""

import sys

from brakefe.cli import main

sys.exit(main())
