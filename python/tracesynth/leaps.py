"""Compatibility path: this module is :mod:`tracesynth.karel.leaps`
(the same module object)."""

import sys

from tracesynth.karel import leaps

sys.modules[__name__] = leaps
