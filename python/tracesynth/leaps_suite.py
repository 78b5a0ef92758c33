"""Compatibility path: this module is :mod:`tracesynth.karel.leaps_suite`
(the same module object)."""

import sys

from tracesynth.karel import leaps_suite

sys.modules[__name__] = leaps_suite
