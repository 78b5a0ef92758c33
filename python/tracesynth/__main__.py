"""``python -m tracesynth``: the command line, as the ``tracesynth`` script runs it."""

import sys

from tracesynth.cli import main

sys.exit(main())
