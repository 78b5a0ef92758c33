"""Differential tests: tracesynth.karel presets against the two PyPI Karel oracles.

* preset "karel"               vs karel 1.3.0 (carpedm20/karel), KarelForSynthesisParser
* preset "karel-for-synthesis" vs karel-for-synthesis 1.4.0 (Bunel et al. 2018 runtime)

The oracles are required (CI installs them, see tests/oracles.py): a missing oracle makes this
module fail at import, it is never skipped.

For every (program, world) pair both interpreters run the same token-syntax program and we
compare: outcome (finished / crashed / limit), reason (crash cause / which limit), the final
world (hero, direction, markers, walls; also on crash and limit: both oracles leave a
well-defined partial state), the full trace (initial state + one snapshot per state-changing
action), the number of primitive action calls (a no-op one counts, as does the action that
crashes) and the number of primitive condition evaluations (`not c( X c)` = one). Marker bags
are not compared: neither oracle has one.

Programs come from our own seeded generator (tests/oracles.py), not from tracesynth's, so the
comparison does not depend on the code under test; a separate, smaller test feeds
`karel.random_program` output to the oracles to check it stays inside each oracle's grammar.
"""

from __future__ import annotations

import collections
import os
import random
import sys
import time

import numpy as np
import pytest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))  # works under any import mode
import oracles as O  # noqa: E402  (imports both oracles; fails loudly if they are missing)
from tracesynth import karel  # noqa: E402

# karel 1.3.0 builds its grid with np.chararray (deprecated in numpy 2, still present).
pytestmark = pytest.mark.filterwarnings("ignore:.*chararray.*:DeprecationWarning")

N_RANDOM = 2000  # random pairs per oracle (the brief asks for >= 2000)
N_OURGEN = 150  # pairs per oracle built from karel.random_program
MAX_REPORTED = 6

EXPECTED_REASON = {
    # oracle reason -> our ex.reason (the strings of the tracesynth API spec)
    "statement-call limit": "statement-call limit",
    "event limit": "event limit",
    "move into wall": "move into wall",
    "pick from empty cell": "pick from empty cell",
    "too many markers on a cell": "too many markers on a cell",
}

ORACLES = {
    "karel": (O.CARPEDM20, O.run_carpedm20),
    "karel-for-synthesis": (O.KFS, O.run_kfs),
}

# Action multiset for "long-running" programs: few moves, no picks -> fewer crashes, more limits.
TURNY = ("turnLeft", "turnRight", "turnLeft", "turnRight", "move", "putMarker")


# ---------------------------------------------------------------------------------------------
# helpers
# ---------------------------------------------------------------------------------------------


def to_ours(pw: O.PlainWorld):
    return karel.World(
        pw.rows,
        pw.cols,
        walls=pw.walls.astype(bool),
        markers=pw.markers.astype(np.uint8),
        hero=tuple(pw.hero),
        direction=pw.direction,
        bag=0,
    )


def _fmt_result(label, outcome, reason, actions, checks, trace_len, final_ascii):
    return (
        f"{label}: outcome={outcome} reason={reason} actions={actions} "
        f"condition_checks={checks} trace_len={trace_len}\n{final_ascii}"
    )


def compare(
    preset: str, program: str, pw: O.PlainWorld
) -> tuple[O.OracleResult, list[str], str | None]:
    """Run oracle and ours; return (oracle result, list of problem kinds, detailed report)."""
    _, run_oracle = ORACLES[preset]
    exp = run_oracle(program, pw)
    problems: list[str] = []
    ex = None
    ours_err = None
    try:
        prog = karel.parse(program, grammar=preset)
        toks = prog.to_tokens()
        if toks.split() != program.split():
            problems.append("to_tokens")
        ex = karel.run(prog, to_ours(pw), semantics=preset, trace=True)
    except Exception as e:  # a crash of ours is a mismatch, reported like the others
        ours_err = f"{type(e).__name__}: {e}"
        problems.append("exception")
    if ex is not None:
        if ex.outcome != exp.outcome:
            problems.append("outcome")
        if exp.reason is None:
            if ex.reason is not None:
                problems.append("reason")
        elif ex.reason != EXPECTED_REASON[exp.reason]:
            problems.append("reason")
        fin = ex.final
        if (fin.rows, fin.cols) != (pw.rows, pw.cols) or not np.array_equal(
            np.asarray(fin.walls, bool), pw.walls
        ):
            problems.append("walls/size")
        if O.snap_of(fin) != exp.final:
            problems.append("final")
        ours_trace = [O.snap_of(w) for w in ex.trace]
        if ours_trace != exp.trace:
            problems.append("trace")
        if ex.actions != exp.actions:
            problems.append("actions")
        if ex.condition_checks != exp.condition_checks:
            problems.append("condition_checks")
    if not problems:
        return exp, problems, None
    lines = [
        f"=== {preset}: {', '.join(problems)}",
        f"program: {program}",
        "world:",
        pw.ascii(),
        _fmt_result(
            "oracle",
            exp.outcome,
            exp.reason,
            exp.actions,
            exp.condition_checks,
            len(exp.trace),
            exp.final.ascii(pw.walls),
        ),
    ]
    if ours_err is not None:
        lines.append(f"ours raised {ours_err}")
    if ex is not None:
        lines.append(
            _fmt_result(
                "ours  ",
                ex.outcome,
                ex.reason,
                ex.actions,
                ex.condition_checks,
                len(ex.trace),
                O.snap_of(ex.final).ascii(pw.walls),
            )
        )
        ours_trace = [O.snap_of(w) for w in ex.trace]
        for i, (a, b) in enumerate(zip(exp.trace, ours_trace, strict=False)):
            if a != b:
                lines.append(
                    f"first trace divergence at snapshot {i}:\noracle:\n{a.ascii(pw.walls)}\n"
                    f"ours:\n{b.ascii(pw.walls)}"
                )
                break
        else:
            if len(exp.trace) != len(ours_trace):
                lines.append(
                    f"traces agree on a common prefix of {min(len(exp.trace), len(ours_trace))}"
                )
    return exp, problems, "\n".join(lines)


def run_cases(preset, cases):
    """cases: iterable of (program, PlainWorld). Returns (results, mismatch reports, counter)."""
    results, reports, kinds = [], [], collections.Counter()
    for program, pw in cases:
        exp, problems, report = compare(preset, program, pw)
        results.append(exp)
        if problems:
            kinds.update(problems)
            reports.append(report)
    return results, reports, kinds


def assert_no_mismatch(preset, n, reports, kinds):
    if reports:
        shown = "\n\n".join(reports[:MAX_REPORTED])
        print(shown)
        raise AssertionError(
            f"{len(reports)} of {n} {preset} cases disagree with the oracle "
            f"(by kind: {dict(kinds)}); first {min(len(reports), MAX_REPORTED)}:\n\n{shown}"
        )


def random_cases(preset, n):
    dialect, _ = ORACLES[preset]
    cases = []
    for i in range(n):
        rng = random.Random(f"tracesynth-diff-{preset}-{i}")
        rows, cols = O.random_size(rng)
        pw = O.random_world(rng, dialect, rows, cols)
        if preset == "karel-for-synthesis" and rng.random() < 0.5:
            program = O.random_program(
                rng, dialect, max_depth=4, max_len=3, p_control=0.6, actions=TURNY
            )
        elif preset == "karel-for-synthesis":
            program = O.random_program(rng, dialect, max_depth=4, max_len=4, p_control=0.5)
        else:
            program = O.random_program(rng, dialect, max_depth=4, max_len=4, p_control=0.45)
        cases.append((program, pw))
    return cases


def fraction(results, pred):
    return sum(1 for r in results if pred(r)) / max(1, len(results))


# ---------------------------------------------------------------------------------------------
# random differential tests
# ---------------------------------------------------------------------------------------------


def test_random_programs_karel_vs_carpedm20():
    t0 = time.time()
    cases = random_cases("karel", N_RANDOM)
    results, reports, kinds = run_cases("karel", cases)
    outcomes = collections.Counter(r.outcome for r in results)
    print(f"karel: {len(cases)} cases in {time.time() - t0:.1f}s, outcomes {dict(outcomes)}")
    assert_no_mismatch("karel", len(cases), reports, kinds)
    # Not degenerate. Measured on these seeds: 61% finished, 39% limit, 64% of runs contain a
    # no-op action, 38% have >= 5 state changes, 64% evaluate a condition.
    assert outcomes["crashed"] == 0, "karel 1.3.0 never crashes"
    assert fraction(results, lambda r: r.outcome == "finished") >= 0.5
    assert fraction(results, lambda r: r.outcome == "limit") >= 0.3
    assert fraction(results, lambda r: r.noop_actions > 0) >= 0.5  # moves into walls / empty picks
    assert fraction(results, lambda r: len(r.trace) >= 6) >= 0.3
    assert fraction(results, lambda r: r.condition_checks > 0) >= 0.5
    assert sum(1 for _, pw in cases if pw.rows != pw.cols) >= len(cases) // 2
    assert any(pw.rows == 1 and pw.cols == 1 for _, pw in cases)
    assert any(max(pw.rows, pw.cols) == 12 for _, pw in cases)


def test_random_programs_kfs_vs_bunel():
    t0 = time.time()
    cases = random_cases("karel-for-synthesis", N_RANDOM)
    results, reports, kinds = run_cases("karel-for-synthesis", cases)
    outcomes = collections.Counter(r.outcome for r in results)
    reasons = collections.Counter(r.reason for r in results)
    print(
        f"karel-for-synthesis: {len(cases)} cases in {time.time() - t0:.1f}s, "
        f"outcomes {dict(outcomes)}, reasons {dict(reasons)}"
    )
    assert_no_mismatch("karel-for-synthesis", len(cases), reports, kinds)
    # Not degenerate. Measured on these seeds: 46.5% finished, 46% crashed (614 move, 191 pick,
    # 118 put), 7.4% limit (147 runs), 25% have >= 5 state changes, 56% evaluate a condition.
    # The exact 999/1000 boundary is covered by test_edge_cases_kfs_vs_bunel.
    assert fraction(results, lambda r: r.outcome == "crashed") >= 0.35
    assert fraction(results, lambda r: r.outcome == "finished") >= 0.35
    assert fraction(results, lambda r: r.outcome == "limit") >= 0.05
    for reason in ("move into wall", "pick from empty cell", "too many markers on a cell"):
        assert reasons[reason] >= 80, (reason, reasons)
    assert fraction(results, lambda r: len(r.trace) >= 6) >= 0.2
    assert fraction(results, lambda r: r.condition_checks > 0) >= 0.45


# ---------------------------------------------------------------------------------------------
# hand-picked edge cases (all still checked against the oracles, not against constants)
# ---------------------------------------------------------------------------------------------


def _pw(rows, cols, hero=(0, 0), direction="E", walls=(), markers=None):
    w = np.zeros((rows, cols), dtype=bool)
    for r, c in walls:
        w[r, c] = True
    m = np.zeros((rows, cols), dtype=np.int64)
    for (r, c), n in (markers or {}).items():
        m[r, c] = n
    return O.PlainWorld(rows, cols, w, m, hero, direction)


def _prog(*stmts):
    return " ".join(["DEF", "run", "m(", *" ".join(stmts).split(), "m)"])


def _worlds():
    return [
        _pw(1, 1),
        _pw(1, 1, direction="N", markers={(0, 0): 1}),
        _pw(3, 5, hero=(1, 2), direction="N", walls=[(0, 2)], markers={(1, 2): 8}),
        _pw(4, 2, hero=(3, 1), direction="W", markers={(3, 1): 9, (2, 1): 2}),
        _pw(6, 6, hero=(2, 3), direction="S", walls=[(4, 3), (2, 2)], markers={(2, 3): 3}),
    ]


def _edge_programs_carpedm20():
    progs = [
        _prog("move"),
        _prog("pickMarker"),
        _prog("putMarker"),
        _prog("turnLeft"),
        _prog("turnRight"),
        _prog("REPEAT R=0 r( move r)"),
        _prog("REPEAT R=19 r( putMarker r)"),
        _prog("REPEAT R=12 r( putMarker r) REPEAT R=3 r( pickMarker r)"),
        _prog("WHILE c( frontIsClear c) w( turnLeft w)"),
        _prog("WHILE c( noMarkersPresent c) w( move w)"),
        _prog("WHILE c( markersPresent c) w( pickMarker w)"),
        _prog("IF c( not c( frontIsClear c) c) i( turnRight i)"),
        _prog("IFELSE c( not c( leftIsClear c) c) i( turnLeft i) ELSE e( move e)"),
        _prog("IFELSE c( rightIsClear c) i( turnRight move i) ELSE e( putMarker e)"),
    ]
    # call-limit boundary: flat sequences and nested repeats around 50 counted calls
    progs += [_prog(*(["turnLeft"] * n)) for n in range(1, 22)]
    progs += [_prog(*(["move", "putMarker"] * n)) for n in range(1, 12)]
    progs += [
        _prog(f"REPEAT R={a} r( turnLeft move r)", *(["putMarker"] * k))
        for a in (5, 10, 15, 16, 17)
        for k in range(0, 8)
    ]
    progs += [
        _prog(f"REPEAT R={a} r( REPEAT R={b} r( turnRight r) r)")
        for a in (1, 2, 3, 5, 8)
        for b in (1, 4, 7, 19)
    ]
    progs += [
        _prog("IF c( frontIsClear c) i( REPEAT R=6 r( move r) i)", *(["turnLeft"] * k))
        for k in range(0, 14)
    ]
    return progs


def _edge_programs_kfs():
    progs = [
        _prog(),
        _prog("move"),
        _prog("pickMarker"),
        _prog("putMarker"),
        _prog("turnLeft"),
        _prog("turnRight"),
        _prog("IF c( frontIsClear c) i( i)"),
        _prog("IFELSE c( markersPresent c) i( i) ELSE e( e)"),
        _prog("REPEAT R=2 r( r)"),
        _prog("REPEAT R=10 r( r)"),
        _prog("WHILE c( frontIsClear c) w( w)"),
        _prog("WHILE c( not c( frontIsClear c) c) w( w)"),
        _prog("REPEAT R=9 r( putMarker r)"),
        _prog("REPEAT R=10 r( putMarker r)"),
        _prog("WHILE c( markersPresent c) w( pickMarker w)"),
        _prog("WHILE c( frontIsClear c) w( move w) move"),
        _prog("WHILE c( noMarkersPresent c) w( turnLeft w)"),
        _prog("IFELSE c( not c( rightIsClear c) c) i( turnLeft i) ELSE e( turnRight move e)"),
    ]

    # 1000-event boundary: three nested repeats (a+1 + a*(b+1 + b*(2c+1)) events) plus k turns
    def events(a, b, c):
        return a + 1 + a * (b + 1 + b * (2 * c + 1))

    shapes = [
        (a, b, c)
        for a in range(2, 11)
        for b in range(2, 11)
        for c in range(2, 11)
        if 985 <= events(a, b, c) <= 999
    ][:4]
    assert shapes, "no nested-repeat shape near the event limit"
    for a, b, c in shapes:
        base = f"REPEAT R={a} r( REPEAT R={b} r( REPEAT R={c} r( turnLeft r) r) r)"
        progs += [_prog(base, *(["turnLeft"] * k)) for k in range(0, 999 - events(a, b, c) + 3)]
        progs += [
            _prog(base, *(["IF c( frontIsClear c) i( i)"] * k))
            for k in (999 - events(a, b, c) - 1, 999 - events(a, b, c), 999 - events(a, b, c) + 1)
        ]
    return progs


def _run_edges(preset, programs):
    cases = [(p, w) for p in programs for w in _worlds()]
    results, reports, kinds = run_cases(preset, cases)
    assert_no_mismatch(preset, len(cases), reports, kinds)
    return results


def test_edge_cases_karel_vs_carpedm20():
    results = _run_edges("karel", _edge_programs_carpedm20())
    outcomes = collections.Counter(r.outcome for r in results)
    assert outcomes["finished"] > 0 and outcomes["limit"] > 0, outcomes


def test_edge_cases_kfs_vs_bunel():
    results = _run_edges("karel-for-synthesis", _edge_programs_kfs())
    outcomes = collections.Counter(r.outcome for r in results)
    assert outcomes["finished"] > 0 and outcomes["limit"] > 0 and outcomes["crashed"] > 0, outcomes


# ---------------------------------------------------------------------------------------------
# tracesynth's own generator must stay inside each oracle's grammar
# ---------------------------------------------------------------------------------------------


def _ourgen_cases(preset):
    dialect, _ = ORACLES[preset]
    cases = []
    for i in range(N_OURGEN):
        rng = random.Random(f"tracesynth-ourgen-{preset}-{i}")
        rows, cols = O.random_size(rng)
        pw = O.random_world(rng, dialect, rows, cols)
        prog = karel.random_program(grammar=preset, max_depth=rng.choice((4, 5, 6, 7, 8)), seed=i)
        cases.append((prog.to_tokens(), pw))
    return cases


def test_random_program_karel_accepted_by_carpedm20():
    cases = _ourgen_cases("karel")
    _, reports, kinds = run_cases("karel", cases)  # OracleSyntaxError propagates = failure
    assert_no_mismatch("karel", len(cases), reports, kinds)


def test_random_program_kfs_accepted_by_bunel():
    cases = _ourgen_cases("karel-for-synthesis")
    _, reports, kinds = run_cases("karel-for-synthesis", cases)
    assert_no_mismatch("karel-for-synthesis", len(cases), reports, kinds)
