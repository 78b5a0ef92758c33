"""Compatibility path: this module is :mod:`tracesynth.karel.julia_serialization`
(the same module object)."""

import sys

from tracesynth.karel import julia_serialization

sys.modules[__name__] = julia_serialization
