"""``python -m tracesynth.cli``: the command line (as ``python -m tracesynth``)."""

import sys

from tracesynth.cli import main

sys.exit(main())
