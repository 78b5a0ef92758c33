"""Compatibility path: this module is :mod:`tracesynth.robotball.demos` (the same module
object)."""

import sys

from tracesynth.robotball import demos

sys.modules[__name__] = demos
