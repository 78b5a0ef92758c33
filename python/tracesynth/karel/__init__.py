"""The Karel world: worlds, programs, semantics presets and the interpreter.

These are the package's own names; the rest of the Karel domain is by module:
:mod:`~tracesynth.karel.envs` (``KarelDemo-v0``), :mod:`~tracesynth.karel.demos`
(demonstrations and transfer), :mod:`~tracesynth.karel.policy` (a program as a policy),
:mod:`~tracesynth.karel.leaps` and :mod:`~tracesynth.karel.leaps_suite` (the LEAPS /
KAREL-HARD tasks and their measured run), and the benchmark sets drawn or converted here
(:mod:`~tracesynth.karel.package_set`, :mod:`~tracesynth.karel.thesis_import`,
:mod:`~tracesynth.karel.julia_serialization`). They import the language; it imports none of
them.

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
statement calls), ``"karel-for-synthesis"`` (wall moves, empty picks and a 10th marker
crash; unlimited bag; 1000 events) and ``"leaps"`` (prog_policies' ``KarelEnvironment`` as
its paper configs set it: a blocked move turns Karel around, an empty pick and an 11th marker
are no-ops, unlimited bag, 10,000 API calls counting actions and perceptions, and a WHILE whose
condition holds in a state it saw hold before ends the run with outcome ``"crashed"``, reason
``"a WHILE loop repeated a state"``; the budget's reason is ``"API-call limit"``).

Traces are bounded: ``run(..., trace=True)`` records at most ``max_trace_bytes`` of
snapshots (``MAX_TRACE_BYTES``, 64 MiB, by default), each counting ``snapshot_bytes(world)``
(the world value and two bytes a cell). A run whose trace would need more ends with outcome
``"limit"`` and reason ``"trace limit"``: its trace holds the first
``max_trace_bytes // snapshot_bytes(world)`` states and its final world is one change further.

>>> spin = karel.parse("REPEAT(R=5, REPEAT(R=5, turnLeft))")
>>> small = karel.World(2, 2)
>>> cut = karel.run(spin, small, max_trace_bytes=10 * karel.snapshot_bytes(small))
>>> cut.outcome, cut.reason, len(cut.trace), cut.actions
('limit', 'trace limit', 10, 10)
"""

from tracesynth._core import (
    MAX_TRACE_BYTES,
    Execution,
    Program,
    World,
    parse,
    random_program,
    run,
    snapshot_bytes,
)

GRAMMARS = ("thesis", "karel", "standard", "karel-for-synthesis")
SEMANTICS = ("thesis", "karel", "karel-for-synthesis", "leaps")

__all__ = [
    "GRAMMARS",
    "MAX_TRACE_BYTES",
    "SEMANTICS",
    "Execution",
    "Program",
    "World",
    "parse",
    "random_program",
    "run",
    "snapshot_bytes",
]
