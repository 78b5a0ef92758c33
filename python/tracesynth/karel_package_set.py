"""Compatibility path: this module is :mod:`tracesynth.karel.package_set` (the same module
object)."""

import sys

from tracesynth.karel import package_set

sys.modules[__name__] = package_set
