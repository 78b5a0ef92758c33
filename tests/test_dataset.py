"""Benchmark datasets: the generator, the format, the shipped set and the command line."""

import json
from pathlib import Path

import jsonschema
import pytest
import tracesynth
from tracesynth import karel
from tracesynth.cli import main

ROOT = Path(__file__).resolve().parent.parent
SHIPPED = ROOT / "envs" / "karel" / "benchmark.json"
SCHEMA = json.loads((ROOT / "envs" / "karel" / "dataset.schema.json").read_text())


def test_shipped_set_is_the_standard_one_and_fits_the_schema():
    data = tracesynth.Dataset.load(SHIPPED)
    assert len(data) == 150
    assert [sum(data[i].depth == d for i in range(150)) for d in (6, 7, 8)] == [50, 50, 50]
    assert data.to_json() == tracesynth.Dataset.standard().to_json()
    jsonschema.validate(json.loads(SHIPPED.read_text()), SCHEMA)
    # The generator's parameters are recorded, and rerunning them reproduces the set: the
    # first problems of a (depth, action target) pair do not depend on how many are asked for,
    # and depth 7's first 13 are its target-3 share.
    params = data.generator
    assert params["depths"] == [6, 7, 8] and params["max_size"] == 12
    assert params["actions"] == [3, 4, 5, 6]
    again = tracesynth.Dataset.generate(depths=[7], actions=[3], per_depth=4, seed=params["seed"])
    shipped = [str(data[50 + i].program) for i in range(4)]
    assert [str(again[i].program) for i in range(4)] == shipped


def test_every_shipped_problem_reproduces_and_is_what_it_says():
    data = tracesynth.Dataset.standard()
    texts = set()
    for i in range(len(data)):
        p = data[i]
        assert p.program.depth == p.depth and p.program.size <= 12
        texts.add(str(p.program))
        assert len(p.examples) == 5 and len(p.held_out) == 5
        for world, trace, output in p.examples:
            run = karel.run(p.program, world)
            assert (run.trace, run.final) == (trace, output)
            assert world.rows == world.cols == 6 and world.bag == 0
        # A depth's 50 problems are shared 13, 13, 12, 12 among the targets 3, 4, 5, 6; a trace
        # holds the initial state and then one state per action.
        target = 3 + sum(i % 50 >= start for start in (13, 26, 38))
        assert any(len(trace) > target for _, trace, _ in p.examples), p.id
        for world, output in p.held_out:
            assert karel.run(p.program, world).final == output
        assert p.transfer(p.program) == 1.0
    assert len(texts) == 150, "deduplicated by text"


def test_a_set_written_by_another_tool_runs_as_it_is(tmp_path):
    program = karel.parse("(pickMarker; (move; putMarker))")
    worlds = [karel.World.random(5, 5, seed=s).with_bag(0) for s in range(3)]
    examples = []
    for w in worlds:
        run = karel.run(program, w)
        examples.append(
            {
                "input": w.to_ascii(),
                "trace": [s.to_ascii() for s in run.trace],
                "output": run.final.to_ascii(),
            }
        )
    doc = {
        "format": "tracesynth-karel-dataset",
        "version": 2,
        "problems": [
            {
                "id": "handmade",
                "grammar": "thesis",
                "semantics": "thesis",
                "program": "(pickMarker; (move; putMarker))",
                "depth": program.depth,
                "examples": examples,
            }
        ],
    }
    jsonschema.validate(doc, SCHEMA)
    path = tmp_path / "mine.json"
    path.write_text(json.dumps(doc))
    data = tracesynth.Dataset.load(path)
    assert data.generator is None and data.ids == ["handmade"]
    problem = data["handmade"]
    assert problem.held_out == [] and problem.transfer(program) is None
    result = tracesynth.synthesize(problem, config="baseline")
    assert result.solved and len(problem.examples) == 3
    for world, trace, _ in problem.examples:
        assert karel.run(result.program, world).trace == trace
    output_mode = tracesynth.synthesize(problem.problem(match="output"), config="baseline")
    assert output_mode.solved


def test_synthesis_on_shipped_problems_transfers_to_held_out_worlds():
    data = tracesynth.Dataset.standard()
    for i in (0, 1, 2):
        result = tracesynth.synthesize(data[i], budget=100_000)
        assert result.solved, data[i]
        assert 0.0 <= data[i].transfer(result.program) <= 1.0
    assert data[-1].id == "d8-049" and data["d6-000"].id == "d6-000"
    with pytest.raises(KeyError):
        data["nope"]
    with pytest.raises(IndexError):
        data[150]


def test_bad_files_name_the_problem_and_field(tmp_path):
    doc = json.loads(SHIPPED.read_text())
    doc["problems"] = doc["problems"][:3]
    doc["problems"][2]["examples"][1]["output"] = doc["problems"][2]["examples"][1]["input"]
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(doc))
    with pytest.raises(ValueError, match=r'problem 2 \("d6-002"\), examples\[1\]\.trace'):
        tracesynth.Dataset.load(path)
    with pytest.raises(ValueError, match="cannot read"):
        tracesynth.Dataset.load(tmp_path / "missing.json")


def test_generate_and_check_from_the_command_line(tmp_path, capsys):
    out = tmp_path / "set.json"
    argv = ["dataset", "generate", "--out", str(out), "--depths", "6", "7", "--per-depth", "2"]
    assert main(argv + ["--seed", "5"]) == 0
    first = out.read_text()
    assert main(argv + ["--seed", "5"]) == 0
    assert out.read_text() == first, "deterministic"
    assert not list(tmp_path.glob(".*tmp*")), "written atomically, no temporary left"
    assert main(["dataset", "check", str(out)]) == 0
    assert "4 valid problems (depth 6: 2, depth 7: 2)" in capsys.readouterr().out
    bad = tmp_path / "bad.json"
    bad.write_text(first.replace('"depth": 7', '"depth": 9', 1))
    assert main(["dataset", "check", str(bad)]) == 2
    assert 'problem 2 ("d7-000"), depth' in capsys.readouterr().err
    # The thesis grammar's smallest programs, Start > Block=Action > an action, have depth 3;
    # their one action makes fewer than the 3 actions of the first target.
    impossible = ["dataset", "generate", "--out", str(out), "--per-depth", "1"]
    assert main(impossible + ["--depths", "3", "--max-attempts", "2000"]) == 2
    assert "only 0 of 1 problems of depth 3 (action target 3)" in capsys.readouterr().err
    assert main(impossible + ["--depths", "2"]) == 2
    assert "no program of depth 2" in capsys.readouterr().err
