"""The fuzz suite over the Python entry points: hypothesis draws inputs, and every input runs
in a persistent worker process (``tests/fuzz_worker.py``) under a memory and a time limit, so
that a crash is a failing example instead of the end of the test run.

The contract each input is held to: the worker never dies (no signal, abort or allocation
past ``MEMORY_LIMIT``) and answers within ``TIME_LIMIT``; an entry point raises nothing but
the exceptions it documents (bad values are ``ValueError``, wrong types ``TypeError``, with a
message of at most ``MAX_MESSAGE`` characters; ``PanicException``, ``OverflowError``,
``SystemError`` and ``MemoryError`` are always failures); and a valid input gives a valid
result (parse, print and parse again gives the same program; a world written reads back).

Profiles (``TRACESYNTH_FUZZ_PROFILE``): ``ci`` (the default, a short pass of the whole suite)
and ``long`` (``scripts/fuzz.sh``), whose number of examples per entry point is
``TRACESYNTH_FUZZ_EXAMPLES``.
"""

import json
import os
import resource
import select
import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

WORKER = Path(__file__).with_name("fuzz_worker.py")
MEMORY_LIMIT = 2 << 30
"""The worker's address-space limit (RLIMIT_AS), 2 GiB."""
TIME_LIMIT = 60.0
"""Seconds the worker may take over one input before it counts as hung."""
MAX_MESSAGE = 2_000
"""The longest error message an entry point may give, in characters."""

settings.register_profile(
    "ci",
    max_examples=40,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
settings.register_profile(
    "long",
    max_examples=int(os.environ.get("TRACESYNTH_FUZZ_EXAMPLES", "2000")),
    deadline=None,
    suppress_health_check=list(HealthCheck),
)
settings.load_profile(os.environ.get("TRACESYNTH_FUZZ_PROFILE", "ci"))

ALWAYS_FAILURES = {"PanicException", "OverflowError", "SystemError", "MemoryError"}


def _limit_memory():
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY_LIMIT, MEMORY_LIMIT))


class Worker:
    """A persistent worker process; a death or a hang is reported for the input in flight,
    and the next call starts a new worker."""

    def __init__(self):
        self.process = None

    def start(self):
        self.process = subprocess.Popen(
            [sys.executable, str(WORKER)],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            preexec_fn=_limit_memory,
        )

    def call(self, entry, **args):
        if self.process is None or self.process.poll() is not None:
            self.start()
        request = json.dumps({"entry": entry, "args": args}, ensure_ascii=True)
        self.process.stdin.write(request + "\n")
        self.process.stdin.flush()
        ready, _, _ = select.select([self.process.stdout], [], [], TIME_LIMIT)
        line = self.process.stdout.readline() if ready else ""
        if line:
            return json.loads(line)
        return self.died(entry, request, hung=not ready)

    def died(self, entry, request, hung):
        self.process.kill()
        self.process.wait()
        stderr = self.process.stderr.read()[-2000:]
        code = self.process.returncode
        self.process = None
        what = f"hung past {TIME_LIMIT} s" if hung else f"died with exit status {code}"
        pytest.fail(f"the worker {what} on {entry} {request[:500]}\n{stderr}")

    def close(self):
        if self.process is not None:
            self.process.kill()
            self.process.wait()


@pytest.fixture(scope="module")
def worker():
    w = Worker()
    yield w
    w.close()


def holds(answer, allowed=("ValueError", "TypeError")):
    """The contract on one answer: a documented exception with a short message, or a result
    whose checks all hold."""
    if answer["outcome"] == "raised":
        kind = answer["type"]
        assert kind not in ALWAYS_FAILURES and kind in allowed, answer
        assert answer["message_chars"] <= MAX_MESSAGE, answer
    else:
        failed = [name for name, ok in answer["checks"].items() if not ok]
        assert not failed, answer


# Inputs: valid texts of each format, mutated. Numbers reach past every bound, strings hold
# lone surrogates, NULs and long runs.
WORDS = [
    "move", "turnLeft", "turnRight", "putMarker", "pickMarker", "frontIsClear",
    "leftIsClear", "rightIsClear", "markersPresent", "noMarkersPresent", "NOT", "not",
    "WHILE", "REPEAT", "IF", "IFELSE", "ELSE", "DEF", "run", "m(", "m)", "c(", "c)", "w(",
    "w)", "r(", "r)", "i(", "i)", "e(", "e)", "R=3", "R=0", "R=99999999999999999999", "(",
    ")", ",", ";", "\ud800", "\x00", "é", "```",
]  # fmt: skip
GRAMMARS = st.sampled_from(["thesis", "karel", "standard", "karel-for-synthesis", "nope", ""])
BIG = st.one_of(
    st.integers(-3, 300),
    st.sampled_from([2**31, 2**32, 2**63 - 1, 2**63, 2**64, -(2**63) - 1, 10**30]),
)
ODD_TEXT = st.text(st.characters(codec=None, blacklist_categories=()), max_size=40)


@st.composite
def program_texts(draw):
    words = draw(st.lists(st.sampled_from(WORDS), max_size=30))
    text = " ".join(words)
    if draw(st.booleans()):
        repeat = draw(st.integers(1, 3000))
        text = "(" + "; ".join(["move"] * repeat) + ")"
    if draw(st.booleans()):
        depth = draw(st.one_of(st.integers(1, 12), st.integers(1, 400)))
        repeat = f"REPEAT(R={draw(st.integers(1, 5))}, "
        text = repeat * depth + (text or "move") + ")" * depth
    return text + draw(ODD_TEXT)


VALID_PROGRAMS = st.sampled_from(
    [
        "move",
        "(putMarker; move; turnLeft)",
        "WHILE(frontIsClear, (putMarker; move))",
        "REPEAT(R=5, (move; IFELSE(markersPresent, pickMarker, putMarker)))",
        "DEF run m( WHILE c( frontIsClear c) w( move w) m)",
    ]
)


@given(text=st.one_of(program_texts(), VALID_PROGRAMS), grammar=GRAMMARS)
def test_parse(worker, text, grammar):
    holds(worker.call("parse", text=text, grammar=grammar))


@given(
    shape=st.tuples(BIG, BIG),
    hero=st.tuples(BIG, BIG),
    direction=st.sampled_from(["N", "E", "S", "W", "x", "", "\ud800"]),
    bag=BIG,
)
def test_world(worker, shape, hero, direction, bag):
    holds(worker.call("world", shape=shape, hero=hero, direction=direction, bag=bag))


@st.composite
def ascii_worlds(draw):
    rows, cols = draw(st.integers(0, 12)), draw(st.integers(0, 12))
    cells = st.sampled_from("#.o23*>^v<")
    grid = ["".join(draw(st.lists(cells, min_size=cols, max_size=cols))) for _ in range(rows)]
    tail = draw(
        st.sampled_from(["", "bag: 3\n", "bag: -1\n", "markers: (0,0)=1\n", "bag: 99999999999\n"])
    )
    return "\n".join(grid) + "\n" + tail + draw(ODD_TEXT)


@given(text=ascii_worlds())
def test_from_ascii(worker, text):
    holds(worker.call("from_ascii", text=text))


BIG_WORLD = (
    "#" * 34
    + "\n"
    + ("#" + ">" + "." * 31 + "#\n")
    + ("#" + "." * 32 + "#\n") * 31
    + "#" * 34
    + "\n"
)


@given(
    program=st.one_of(VALID_PROGRAMS, program_texts()),
    world=st.sampled_from(["#####\n#>o.#\n#####\n", "###\n#>#\n###\n", "bad", BIG_WORLD]),
    semantics=st.sampled_from(["thesis", "karel", "karel-for-synthesis", "nope"]),
    trace=st.booleans(),
)
def test_run(worker, program, world, semantics, trace):
    holds(worker.call("run", program=program, world=world, semantics=semantics, trace=trace))


def _shipped_piece():
    root = Path(__file__).resolve().parent.parent
    data = json.loads((root / "envs" / "karel" / "benchmark.json").read_text())
    data["problems"] = data["problems"][:2]
    return data


SHIPPED = _shipped_piece()
JSON_VALUES = st.recursive(
    st.one_of(st.none(), st.booleans(), BIG, st.floats(), ODD_TEXT),
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(ODD_TEXT, inner, max_size=4),
    max_leaves=12,
)


@st.composite
def dataset_texts(draw):
    data = json.loads(json.dumps(SHIPPED))
    target = data if draw(st.booleans()) else data["problems"][draw(st.integers(0, 1))]
    key = draw(st.sampled_from(sorted(target)))
    target[key] = draw(JSON_VALUES)
    return json.dumps(data)


@given(text=st.one_of(dataset_texts(), ODD_TEXT))
def test_dataset_load(worker, text):
    holds(worker.call("dataset_load", text=text))


@given(
    depths=st.lists(st.integers(-1, 12), min_size=0, max_size=3),
    per_depth=st.integers(-1, 3),
    rows=st.integers(-1, 12),
    cols=st.integers(-1, 12),
    markers=st.tuples(st.integers(-1, 9), st.integers(-1, 9)),
    max_attempts=st.integers(-1, 2_000),
)
def test_dataset_generate(worker, depths, per_depth, rows, cols, markers, max_attempts):
    kwargs = dict(depths=depths, per_depth=per_depth, rows=rows, cols=cols, markers=markers)
    holds(
        worker.call("dataset_generate", **kwargs, worlds=2, held_out=1, max_attempts=max_attempts)
    )


PROBE = {
    "name": "probe",
    "prior": None,
    "probe": {
        "fit": "Io",
        "depth_aware": False,
        "cycle": 20000,
        "schedule": "StopWithoutImprovement",
        "max_resets": 100,
    },
    "equivalence": "Off",
    "beam": None,
}
BEAM = {
    "name": "signatures",
    "prior": None,
    "probe": None,
    "equivalence": "Trace",
    "beam": {"width": 3, "nodes_per_depth": 2, "max_shape_depth": 9, "tie_seed": 0},
}


@st.composite
def config_dicts(draw):
    """A configuration dict as a result's stats give it, one number in it changed."""
    config = json.loads(json.dumps(draw(st.sampled_from([PROBE, BEAM]))))
    part = config["probe"] or config["beam"]
    part[draw(st.sampled_from(sorted(k for k, v in part.items() if isinstance(v, int))))] = draw(
        BIG
    )
    return config


@settings(max_examples=max(10, settings().max_examples // 4))
@given(
    problem=st.integers(0, 3),
    budget=st.one_of(st.integers(-1, 3_000), BIG),
    config=st.one_of(st.sampled_from([None, "probe", "baseline", "nope"]), config_dicts()),
)
def test_synthesize(worker, problem, budget, config):
    holds(worker.call("synthesize", problem=problem, budget=budget, config=config))


ACTIONS = st.one_of(
    st.integers(-2, 8), st.sampled_from([2**64, 1.7, float("nan"), float("inf"), "3", None])
)


@st.composite
def env_cases(draw):
    env_id = draw(st.sampled_from(["KarelDemo-v0", "RobotBallGrid-v0", "RobotBall-v0"]))
    options = st.fixed_dictionaries(
        {},
        optional={
            "task": st.one_of(
                st.sampled_from(["random", "corridor", "carry-right", "nope"]), JSON_VALUES
            ),
            "max_steps": st.one_of(st.integers(-1, 50), BIG),
        },
    )
    # Half the cases make the env with its defaults, so that the steps are reached.
    kwargs = draw(options) if draw(st.booleans()) else {}
    if env_id == "RobotBall-v0":
        actions = draw(st.lists(st.lists(st.floats(-2, 2), min_size=3, max_size=3), max_size=8))
    else:
        actions = draw(st.lists(ACTIONS, max_size=8))
    return env_id, kwargs, actions


@given(case=env_cases(), seed=st.integers(0, 2**32))
def test_env_steps(worker, case, seed):
    env_id, kwargs, actions = case
    holds(worker.call("env_steps", env_id=env_id, kwargs=kwargs, seed=seed, actions=actions))


@given(
    text=st.one_of(
        program_texts().map(lambda p: f"Here is the program:\n```karel\n{p}\n```\nDone."),
        ODD_TEXT,
    ),
    grammar=GRAMMARS,
)
def test_read_answer(worker, text, grammar):
    holds(worker.call("read_answer", text=text, grammar=grammar))


@given(
    lines=st.lists(
        st.one_of(
            st.fixed_dictionaries(
                {
                    "problem": st.sampled_from(["d6-000", "nope"]),
                    "completions": st.lists(ODD_TEXT, max_size=3),
                }
            ).map(json.dumps),
            ODD_TEXT,
        ),
        max_size=4,
    )
)
def test_read_samples(worker, lines):
    holds(
        worker.call("read_samples", text="\n".join(lines)), ("ValueError", "TypeError", "LLMError")
    )


@given(
    program=st.one_of(
        st.sampled_from(["(WHILE(notAtRight, moveRight); grab)", "IF(atTop, drop, grab)"]),
        st.lists(
            st.sampled_from(
                ["moveRight", "grab", "drop", "WHILE", "IF", "(", ")", ",", ";", "atTop", "\ud800"]
            ),
            max_size=20,
        ).map(" ".join),
    ),
    state=st.fixed_dictionaries(
        {"robot": st.tuples(BIG, BIG), "ball": st.tuples(BIG, BIG), "size": BIG},
        optional={"holds": st.booleans()},
    ),
)
def test_grid_actions(worker, program, state):
    holds(worker.call("grid_actions", program=program, state=state))
