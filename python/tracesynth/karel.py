"""The Karel world: worlds, programs, semantics presets and the interpreter.

>>> from tracesynth import karel
>>> world = karel.World.from_ascii('''
... #####
... #>o.#
... #####
... ''')
>>> program = karel.parse("(move; pickMarker; move; putMarker)")
>>> run = karel.run(program, world)
>>> run.outcome, run.actions, len(run.trace)
('finished', 4, 5)
>>> print(run.final.to_ascii(), end="")
#####
#..>#
#####
bag: 0
markers: (0,2)=1

Grammars (``grammar=``): ``"thesis"`` (the thesis' Appendix A grammar, REPEAT 1..5, a
sequence starts with an action), ``"karel"`` / ``"standard"`` (any sequence, REPEAT 0..19 as
PyPI ``karel`` 1.3.0) and ``"karel-for-synthesis"`` (REPEAT 2..10 as Bunel et al.).

Semantics (``semantics=``): ``"thesis"`` (failures are no-ops, finite bag, WHILE capped at
``2 * max(rows + 2, cols + 2)`` iterations), ``"karel"`` (no-ops, unlimited bag, 50
statement calls) and ``"karel-for-synthesis"`` (wall moves, empty picks and a 10th marker
crash; unlimited bag; 1000 events).
"""

from tracesynth._core import Execution, Program, World, parse, random_program, run

GRAMMARS = ("thesis", "karel", "standard", "karel-for-synthesis")
SEMANTICS = ("thesis", "karel", "karel-for-synthesis")

__all__ = [
    "GRAMMARS",
    "SEMANTICS",
    "Execution",
    "Program",
    "World",
    "parse",
    "random_program",
    "run",
]
