"""``python -m sim.cli``: the same entry point as the ``epso-sim`` console script."""

import sys

from sim.cli import main

sys.exit(main())
