"""tracesynth: robot behaviour learned from demonstrations by program synthesis.

The Rust core lives in :mod:`tracesynth._core`; this package adds the Pythonic layer:

- :mod:`tracesynth.karel` -- the Karel world, its grammars, parser and interpreter.
- :class:`Problem`, :func:`synthesize`, :func:`configs` -- the synthesis engine on Karel
  demonstrations.
- ``tracesynth`` -- the command line (:mod:`tracesynth.cli`).
"""

from tracesynth import karel
from tracesynth._core import Problem, SynthesisResult, __version__, configs, synthesize

__all__ = ["Problem", "SynthesisResult", "__version__", "configs", "karel", "synthesize"]
