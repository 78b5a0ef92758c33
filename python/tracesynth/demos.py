"""Compatibility path: this module is :mod:`tracesynth.karel.demos` (the same module object),
whose :class:`ProgramPolicy` is :mod:`tracesynth.karel.policy`'s and whose
:class:`TransferRow` is :mod:`tracesynth.transfer`'s."""

import sys

from tracesynth.karel import demos

sys.modules[__name__] = demos
