"""tracesynth: robot behaviour learned from demonstrations by program synthesis.

The Rust core lives in :mod:`tracesynth._core`; this package adds the Pythonic layer:

- :mod:`tracesynth.karel` -- the Karel world, its grammars, parser and interpreter.
- :class:`Problem`, :func:`synthesize`, :func:`configs` -- the synthesis engine on Karel
  demonstrations.
- :class:`Dataset`, :class:`BenchmarkProblem` -- benchmark sets: the thesis' generator and the
  versioned JSON format; :func:`bench` runs configurations over one, resumably.
- :mod:`tracesynth.prior` -- HYSYNTH priors from LLMs: prompts, an OpenAI-compatible client,
  a samples cache; :func:`read_answer`, :func:`count_answers` and :class:`PriorCounts` read
  answers and count their rules per depth.
- ``tracesynth`` -- the command line (:mod:`tracesynth.cli`).
"""

from tracesynth import karel, prior
from tracesynth._core import (
    BenchmarkProblem,
    Dataset,
    PriorCounts,
    Problem,
    SynthesisResult,
    __version__,
    bench,
    configs,
    count_answers,
    read_answer,
    synthesize,
)

__all__ = [
    "BenchmarkProblem",
    "Dataset",
    "PriorCounts",
    "Problem",
    "SynthesisResult",
    "__version__",
    "bench",
    "configs",
    "count_answers",
    "karel",
    "prior",
    "read_answer",
    "synthesize",
]
