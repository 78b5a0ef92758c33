"""The two sets drawn as PyPI karel 1.3.0 draws them: the shipped files, the generator, the CLI.

The traces are checked against karel 1.3.0's own interpreter through the adapter of
tests/oracles.py (its own parser and tap, not the generator's) and against the ``karel`` preset;
the filters are recounted here from the stored worlds and the package's lexer, not taken from
the generator.
"""

from __future__ import annotations

import json
import os
import re
import sys
from collections import Counter
from pathlib import Path

import jsonschema
import numpy as np
import pytest
import tracesynth
from tracesynth import karel, karel_package_set
from tracesynth.cli import main

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))  # works under any import mode
import oracles as O  # noqa: E402  (fails loudly when the karel package is missing)

pytestmark = pytest.mark.filterwarnings("ignore:.*chararray.*:DeprecationWarning")

ROOT = Path(__file__).resolve().parent.parent
SCHEMA = json.loads((ROOT / "envs" / "karel" / "dataset.schema.json").read_text())
KINDS = ("shallow", "deep")
COMMAND = re.compile(
    r"^tracesynth dataset karel-package --kind (shallow|deep) --count (\d+) --seed (\d+)$"
)


def path(kind: str) -> Path:
    return ROOT / "envs" / "karel" / f"karel-package-{kind}.json"


def shipped(kind: str) -> dict:
    return json.loads(path(kind).read_text())


def recorded(kind: str) -> tuple[int, int]:
    """The count and seed the shipped file says it was made with."""
    m = COMMAND.match(shipped(kind)["source"]["converted_by"])
    assert m is not None and m.group(1) == kind, shipped(kind)["source"]["converted_by"]
    return int(m.group(2)), int(m.group(3))


def tokens(program: str) -> str:
    return karel.parse(program, grammar="karel").to_tokens()


def lexed(code: str) -> list:
    """The token types of ``code`` by karel 1.3.0's own lexer (the oracle's parser)."""
    lexer = O._cm_parser().lexer.clone()
    lexer.input(code)
    return [(t.type, t.value) for t in iter(lexer.token, None)]


def plain(text: str) -> O.PlainWorld:
    w = karel.World.from_ascii(text)
    return O.PlainWorld(
        w.rows, w.cols, np.asarray(w.walls), np.asarray(w.markers), tuple(w.hero), str(w.direction)
    )


@pytest.mark.parametrize("kind", KINDS)
def test_the_shipped_file_is_what_the_command_makes_with_its_seed(kind, tmp_path, capsys):
    count, seed = recorded(kind)
    assert count == 60
    out = tmp_path / f"{kind}.json"
    assert main(["dataset", "karel-package", "--kind", kind, "--count", str(count)]
                + ["--seed", str(seed), "--out", str(out), "--quiet"]) == 0  # fmt: skip
    assert f"wrote 60 {kind} problems to {out}" in capsys.readouterr().out
    assert out.read_text() == path(kind).read_text()
    assert tracesynth.Dataset.named(f"karel-package-{kind}").to_json() == path(kind).read_text()
    # The first problems do not depend on how many are asked for.
    prefix = karel_package_set.generate(kind, 4, seed)
    assert prefix["problems"] == shipped(kind)["problems"][:4]
    other = karel_package_set.generate(kind, 4, seed + 1)
    assert other["problems"][0]["program"] != prefix["problems"][0]["program"]


@pytest.mark.parametrize("kind", KINDS)
def test_the_shipped_file_loads_by_name_and_validates(kind):
    doc = shipped(kind)
    jsonschema.validate(doc, SCHEMA)
    assert "karel-package-" + kind in tracesynth.Dataset.SHIPPED
    data = tracesynth.Dataset.named(f"karel-package-{kind}")
    assert len(data) == 60 and data.to_json() == tracesynth.Dataset.load(path(kind)).to_json()
    assert doc["generator"] is None
    assert doc["source"]["commit"] == "karel==1.3.0"
    notes = " ".join(doc["source"]["notes"])
    for needle in ("world_size=(8, 8)", "wall_ratio=0.1", "marker_ratio=0.15", "6 x 6 interior"):
        assert needle in notes, needle
    assert f"stmt_max_depth={3 if kind == 'shallow' else 5}" in notes


@pytest.mark.parametrize("kind", KINDS)
def test_every_trace_is_karel_1_3_0s_and_the_presets(kind):
    for p in shipped(kind)["problems"]:
        assert (p["grammar"], p["semantics"]) == ("karel", "karel")
        code = tokens(p["program"])
        program = karel.parse(code, grammar="karel")
        assert program.depth == p["depth"], p["id"]
        assert len(p["examples"]) == 5 and len(p["held_out"]) == 5, p["id"]
        worlds = [(e["input"], e["trace"]) for e in p["examples"]]
        worlds += [(h["input"], None) for h in p["held_out"]]
        outputs = [e["output"] for e in p["examples"]] + [h["output"] for h in p["held_out"]]
        for (start, trace), output in zip(worlds, outputs, strict=True):
            oracle = O.run_carpedm20(code, plain(start))
            assert oracle.outcome == "finished", (p["id"], start)
            assert oracle.final == O.snap_of(karel.World.from_ascii(output)), p["id"]
            ours = karel.run(program, karel.World.from_ascii(start), semantics="karel")
            assert ours.outcome == "finished" and ours.final.to_ascii() == output, p["id"]
            if trace is not None:
                assert oracle.trace == [O.snap_of(karel.World.from_ascii(w)) for w in trace]
                assert [w.to_ascii() for w in ours.trace] == trace, p["id"]


@pytest.mark.parametrize("kind", KINDS)
def test_the_filters_hold_on_every_problem(kind):
    problems = shipped(kind)["problems"]
    assert [p["id"] for p in problems] == [f"{kind}-{i:03d}" for i in range(60)]
    assert len({p["program"] for p in problems}) == 60
    counts = Counter()
    for p in problems:
        changes = [len(e["trace"]) - 1 for e in p["examples"]]
        assert sum(n > 0 for n in changes) >= 3, (p["id"], changes)
        assert max(changes) >= 3, (p["id"], changes)
        lex = lexed(tokens(p["program"]))
        if kind == "deep":
            assert len(lex) >= 22, (p["id"], len(lex))
        repeats = [value for type_, value in lex if type_ == "INT"]
        assert all(1 <= n <= 5 for n in repeats), (p["id"], repeats)
        counts.update(repeats)
        for h in p["held_out"]:
            assert h["input"] not in [e["input"] for e in p["examples"]]
        for text in [e["input"] for e in p["examples"]] + [h["input"] for h in p["held_out"]]:
            lines = text.splitlines()
            # 8 x 8 with the border, as karel's world_size counts it
            assert len(lines[0]) == 8 and sum(set(line) <= set("#.o^>v<") for line in lines) == 8
            w = karel.World.from_ascii(text)
            assert (w.rows, w.cols) == (6, 6)
            assert np.asarray(w.markers).max() <= 1  # random_world puts at most one per cell
    assert set(counts) == {1, 2, 3, 4, 5}, counts  # the counts are drawn from all of 1..5


def test_the_sets_differ_in_size():
    def sizes(kind):
        return [len(lexed(tokens(p["program"]))) for p in shipped(kind)["problems"]]

    shallow, deep = sizes("shallow"), sizes("deep")
    assert min(shallow) < 22 <= min(deep)
    assert sum(deep) / len(deep) > sum(shallow) / len(shallow)


def test_the_oracles_parser_still_runs_after_the_generator_built_its_own():
    program = "DEF run m( WHILE c( frontIsClear c) w( move putMarker w) m)"
    world = O.PlainWorld(1, 4, np.zeros((1, 4), bool), np.zeros((1, 4), int), (0, 0), "E")
    before = O.run_carpedm20(program, world)
    karel_package_set.generate("shallow", 2, 9)
    after = O.run_carpedm20(program, world)
    assert before == after and len(after.trace) == 7
    start = karel.World(1, 4, walls=[[0] * 4], markers=[[0] * 4], hero=(0, 0), direction="E")
    ours = karel.run(karel.parse(program, grammar="karel"), start, semantics="karel")
    assert [O.snap_of(w) for w in ours.trace] == after.trace


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (("middle", 5, 1), "unknown kind 'middle'; known: shallow, deep"),
        (("deep", 0, 1), "count must be a positive integer"),
        (("deep", 2.5, 1), "count must be a positive integer"),
        (("deep", 5, -1), "seed must be an integer in 0..2**32-1"),
        (("deep", 5, 2**32), "seed must be an integer in 0..2**32-1"),
    ],
)
def test_bad_arguments_are_named(args, message):
    with pytest.raises(ValueError, match=re.escape(message)):
        karel_package_set.generate(*args)


def test_too_few_draws_say_what_was_rejected():
    with pytest.raises(ValueError, match=r"deep: only 0 of 5 problems in 3 draws \(seed 1\)"):
        karel_package_set.generate("deep", 5, 1, max_draws=3)
    with pytest.raises(ValueError, match="max_draws must be a positive integer"):
        karel_package_set.generate("deep", 5, 1, max_draws=0)


def test_the_command_reports_errors(tmp_path, capsys):
    out = tmp_path / "x.json"
    assert main(["dataset", "karel-package", "--kind", "deep", "--count", "0"]
                + ["--seed", "1", "--out", str(out)]) == 2  # fmt: skip
    assert "tracesynth: error: count must be a positive integer" in capsys.readouterr().err
    assert not out.exists()
    with pytest.raises(SystemExit):
        main(["dataset", "karel-package", "--kind", "medium", "--seed", "1", "--out", str(out)])
    assert "invalid choice: 'medium'" in capsys.readouterr().err


def test_a_missing_karel_package_says_how_to_install_it(monkeypatch, tmp_path, capsys):
    monkeypatch.setattr(karel_package_set._Package, "_instance", None)
    monkeypatch.setitem(sys.modules, "karel", None)
    with pytest.raises(ImportError, match=re.escape("pip install --no-deps karel==1.3.0")):
        karel_package_set.generate("shallow", 1, 1)
    out = tmp_path / "x.json"
    assert main(["dataset", "karel-package", "--kind", "shallow", "--seed", "1"]
                + ["--out", str(out)]) == 2  # fmt: skip
    assert "need PyPI karel 1.3.0" in capsys.readouterr().err
