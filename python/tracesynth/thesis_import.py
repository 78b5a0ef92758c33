"""Compatibility path: this module is :mod:`tracesynth.karel.thesis_import`
(the same module object)."""

import sys

from tracesynth.karel import thesis_import

sys.modules[__name__] = thesis_import
