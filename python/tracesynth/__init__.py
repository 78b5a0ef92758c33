"""tracesynth: robot behaviour learned from demonstrations by program synthesis.

The Rust core lives in :mod:`tracesynth._core`; this package adds the Pythonic layer:

- :mod:`tracesynth.karel` -- the Karel world, its grammars, parser and interpreter.
- :class:`Problem`, :func:`synthesize`, :func:`configs` -- the synthesis engine on Karel
  demonstrations.
- :class:`Dataset`, :class:`BenchmarkProblem` -- benchmark sets: the thesis' generator and the
  versioned JSON format; :func:`bench` runs configurations over one, resumably.
- ``tracesynth`` -- the command line (:mod:`tracesynth.cli`).
"""

from tracesynth import karel
from tracesynth._core import (
    BenchmarkProblem,
    Dataset,
    Problem,
    SynthesisResult,
    __version__,
    bench,
    configs,
    synthesize,
)

__all__ = [
    "BenchmarkProblem",
    "Dataset",
    "Problem",
    "SynthesisResult",
    "__version__",
    "bench",
    "configs",
    "karel",
    "synthesize",
]
