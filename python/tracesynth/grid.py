"""Compatibility path: this module is :mod:`tracesynth.robotball.grid`
(the same module object)."""

import sys

from tracesynth.robotball import grid

sys.modules[__name__] = grid
