"""tracesynth: robot behaviour learned from demonstrations by program synthesis.

The Rust core lives in :mod:`tracesynth._core`; this package adds the Pythonic layer:

- :mod:`tracesynth.karel` -- the Karel world, its grammars, parser and interpreter.
- ``tracesynth`` -- the command line (:mod:`tracesynth.cli`).
"""

from tracesynth import karel
from tracesynth._core import __version__

__all__ = ["__version__", "karel"]
