"""``python -m agents.cli``: the ``biped`` command line."""

import sys

from . import main

sys.exit(main())
