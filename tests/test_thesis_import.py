"""The thesis' own Karel set: the Julia Serialization reader, the conversion, the shipped file.

The .jls file lives in ../shared/thesis-data beside the repository (read-only). Expected values
were decoded by hand from its bytes (offsets below), not taken from the code under test.
"""

import doctest
import json
import random
import re
from collections import Counter
from pathlib import Path

import jsonschema
import pytest
import tracesynth
from tracesynth import julia_serialization as jl
from tracesynth import karel, thesis_import
from tracesynth.cli import main

ROOT = Path(__file__).resolve().parent.parent
JLS = Path(__file__).parents[2] / "shared" / "thesis-data" / "karel_dataset_experiments.jls"
SHIPPED = ROOT / "envs" / "karel" / "thesis-benchmark.json"
SCHEMA = json.loads((ROOT / "envs" / "karel" / "dataset.schema.json").read_text())
LEFT_OUT = {"t6-043", "t8-002", "t8-022"}


@pytest.fixture(scope="module")
def raw():
    return JLS.read_bytes()


@pytest.fixture(scope="module")
def thesis():
    return jl.load(JLS, thesis_import.JULIA_TYPES)


def test_the_file_holds_150_problems_50_per_thesis_depth(raw, thesis):
    assert raw[:4] == b"7JL\x1a", "the header tag, 'JL', format version 26"
    assert (thesis["target"], thesis["max_depth"]) == (5, 8)
    programs = thesis["programs"]
    assert len(programs) == 150
    assert [p["depth"] for p in programs] == [6] * 50 + [7] * 50 + [8] * 50
    assert all(len(p[k]) == 5 for p in programs for k in ("worlds", "finals", "traces"))
    # per_world_actions counts the snapshots after the initial state.
    for p in programs:
        lengths = [len(t.fields["exec_path"]) - 1 for t in p["traces"]]
        assert p["per_world_actions"] == lengths


def test_the_first_problem_as_its_bytes_say(raw, thesis):
    first = thesis["programs"][0]
    # 0x153: SHARED_REF (57), String (33) of 125 bytes, the text at 0x156.
    assert raw[0x153:0x156] == bytes([57, 33, 125])
    assert first["program"] == raw[0x156 : 0x156 + 125].decode()
    assert first["program"].split() == (
        "begin turnRight begin pickMarker begin move putMarker end end end".split()
    )
    world = first["worlds"][0]
    hero = world.fields["hero"].fields
    # 0x250: Tuple (20) of 2: Int64 literals 4 and 3 (0xdf is 0); 0x27a: Direction as Int32 2.
    assert raw[0x250:0x254] == bytes([20, 2, 0xDF + 4, 0xDF + 3])
    assert raw[0x27A:0x27F] == bytes([2, 0, 0, 0, 0xDF])
    assert (hero["position"], hero["direction"].value, hero["marker_count"]) == ((4, 3), 2, 0)
    # 0x1dd: Array (21) of Bool (69), dims (8, 8), then the run-length bytes of the walls.
    assert raw[0x1DD:0x1E3] == bytes([21, 69, 20, 2, 0xDF + 8, 0xDF + 8])
    runs = raw[0x1E3:0x1F2]
    column_major = [bool(b >> 7) for b in runs for _ in range(b & 0x7F)]
    assert world.fields["world"].dims == (8, 8) and world.fields["world"].values == column_major
    assert world.fields["markers"] == {(7, 4): 1, (3, 2): 1, (4, 5): 1, (6, 3): 1, (2, 6): 1}


def test_the_first_world_converts_to_this_grid():
    # By hand from the bytes above: walls [y, x] and the hero and markers at (x, y), 1-based
    # with the border, become row y - 2, column x - 2 of the interior; 2 is East.
    expected = karel.World.from_ascii(
        """
########
##o.####
#..>.o.#
#.....o#
#..o...#
#o...#.#
###....#
########
"""
    )
    world, trace, _ = tracesynth.Dataset.thesis()["t6-000"].examples[0]
    assert world == expected
    # turnRight (East to South), no marker to pick, a move south, an empty bag.
    assert [(w.hero, w.direction) for w in trace] == [((1, 2), "E"), ((1, 2), "S"), ((2, 2), "S")]


def test_the_thesis_ran_every_repeat_five_times(thesis):
    # The 37th depth-6 problem (t6-036): "putMarker; REPEAT(R = 2, turnLeft)", an empty bag; every
    # stored trace turns left five times.
    entry = thesis["programs"][36]
    assert re.sub(r"\s+", " ", entry["program"]).startswith("begin putMarker REPEAT(R = 2,")
    for trace in entry["traces"]:
        directions = [s.fields["hero"].fields["direction"].value for s in trace.fields["exec_path"]]
        assert len(directions) == 6 and len(set(directions)) == 4
    shipped = tracesynth.Dataset.thesis()["t6-036"]
    assert str(shipped.program) == "(putMarker; REPEAT(R=5, turnLeft))"


def test_a_wall_under_the_start_is_opened_and_markers_on_walls_dropped(thesis):
    entry = thesis["programs"][3]  # t6-003, example 3
    state = entry["worlds"][3].fields
    x, y = state["hero"].fields["position"]
    assert state["world"][(y, x)], "the thesis' hero starts on a wall"
    on_walls = {xy for xy in state["markers"] if state["world"][(xy[1], xy[0])]}
    assert on_walls == {(5, 5), (x, y)}, "one under the hero, one out of reach"
    world = tracesynth.Dataset.thesis()["t6-003"].examples[3][0]
    assert world.hero == (y - 2, x - 2) and not world.walls[y - 2][x - 2]
    assert world.markers[y - 2][x - 2] == 1, "kept: the hero can pick it"
    assert world.walls[3][3] and world.markers[3][3] == 0, "dropped: nothing reaches it"


def test_conversion_leaves_out_only_what_it_cannot_represent():
    doc, left_out = thesis_import.convert(JLS)
    assert {reason.split(":")[0] for reason in left_out} == LEFT_OUT
    assert all("the hero starts on a wall" in reason for reason in left_out)
    ids = [p["id"] for p in doc["problems"]]
    expected = [f"t{d}-{i:03d}" for d in (6, 7, 8) for i in range(50)]
    assert ids == [i for i in expected if i not in LEFT_OUT], "the file's order, gaps kept"
    notes = doc["source"]["notes"]
    assert notes[0].startswith("the file holds 150 problems (depth 6: 50, depth 7: 50, depth 8:")
    assert sum(n.split(":")[0] in LEFT_OUT and "left out" in n for n in notes) == 3


def test_the_shipped_file_is_what_the_command_makes(tmp_path, capsys):
    out = tmp_path / "thesis.json"
    assert main(["dataset", "import-thesis", str(JLS), "--out", str(out)]) == 0
    captured = capsys.readouterr()
    assert "wrote 147 problems" in captured.out
    assert "3 of 150 problems could not be represented" in captured.out
    assert captured.err.count("tracesynth: warning: ") == 3
    assert out.read_text() == SHIPPED.read_text()
    assert tracesynth.Dataset.thesis().to_json() == SHIPPED.read_text()
    assert not list(tmp_path.glob(".*tmp*")), "written atomically"


def test_the_shipped_set_loads_and_reproduces_its_traces():
    data = tracesynth.Dataset.thesis()
    assert len(data) == 147 and data.generator is None
    jsonschema.validate(json.loads(SHIPPED.read_text()), SCHEMA)
    source = data.source
    assert source["commit"] == "fa18c5c8" and "HYSYNTH_julia" in source["repository"]
    by_thesis_depth = Counter(int(i[1]) for i in data.ids)
    assert by_thesis_depth == {6: 49, 7: 50, 8: 48}
    # The format counts depth as the thesis (Herb.jl) does, so the thesis' labels stand.
    for i in range(len(data)):
        p = data[i]
        assert p.depth == p.program.depth == int(p.id[1])
        assert len(p.examples) == 5 and p.held_out == [] and p.transfer(p.program) is None
        for world, trace, output in p.examples:
            run = karel.run(p.program, world, semantics="thesis")
            assert run.outcome == "finished" and (run.trace, run.final) == (trace, output)
    assert tracesynth.Dataset.named("thesis").to_json() == data.to_json()
    assert "thesis" in tracesynth.Dataset.SHIPPED


def test_shipped_names_reach_the_command_line(tmp_path, capsys):
    assert main(["dataset", "check", "thesis"]) == 0
    assert "thesis: 147 valid problems" in capsys.readouterr().out
    out = tmp_path / "r.jsonl"
    argv = ["bench", "run", "--dataset", "thesis", "--configs", "baseline", "--out", str(out)]
    assert main(argv + ["--budget", "200", "--quiet"]) == 0
    rows = [json.loads(line) for line in out.read_text().splitlines()]
    assert len(rows) == 147 and all(r["transfer"] is None for r in rows)
    assert main(["bench", "report", str(out), "--out", str(tmp_path / "report")]) == 0
    assert "| baseline, budget 200 |" in (tmp_path / "report" / "report.md").read_text()
    assert main(argv + ["--domain", "robotball-grid"]) == 2
    assert "the 'thesis' set is Karel's" in capsys.readouterr().err


def test_program_text_reads_the_julia_forms():
    text = "REPEAT(R = 2, IFELSE(NOT(leftIsClear), begin\n pickMarker\n move\n end, putMarker))"
    program, depth = thesis_import.program_text(text)
    assert program == "REPEAT(R=2, IFELSE(NOT(leftIsClear), (pickMarker; move), putMarker))"
    # Start, Block, REPEAT, Block, IFELSE, Block (pickMarker; Block), Block = move, move.
    assert depth == 8
    assert thesis_import.program_text(text, repeat=5)[0].startswith("REPEAT(R=5, ")
    for bad, message in [
        ("begin move end", "expected a statement"),
        ("begin IF(frontIsClear, move) move end", "expected an action"),
        ("WHILE(move, move)", "expected a condition"),
        ("move move", "unexpected 'move' at offset 5"),
        ("IF(frontIsClear, move", "expected ')'"),
        ("move;", "unexpected ';'"),
    ]:
        with pytest.raises(ValueError, match=re.escape(message)):
            thesis_import.program_text(bad)


def test_bad_streams_raise_value_error_with_the_offset(raw):
    header = raw[:8]
    cases = [
        (raw[:5000], r"byte \d+: truncated"),
        (b"8JL" + raw[3:], "byte 0: not a Julia serialization stream"),
        (header + bytes([22, 1]), r"byte 8: unsupported tag 22 \(Expr\)"),
        (header + bytes([33, 9]) + b"short", r"byte 9: count 9 does not fit in the 5 bytes left"),
        (header + bytes([44, 7, 0]), "byte 8: back-reference to slot 7"),
        (header + bytes([21, 69, 0xDF + 3, 0x80]), "byte 11: bad Bool run 0 with 3 values left"),
        (header + bytes([20, 1]) * 100 + bytes([0xDF]), "nested deeper than 64"),
        (header + bytes([0xDF, 0xDF]), "byte 9: 1 bytes after the value"),
        (raw[:3] + bytes([31]) + raw[4:], "byte 3: format version 31 is newer than 30"),
    ]
    for data, message in cases:
        with pytest.raises(ValueError, match=message):
            jl.loads(data, thesis_import.JULIA_TYPES)
    with pytest.raises(ValueError, match=r"type HerbBenchmarks\.Karel_2018\.KarelState is not"):
        jl.loads(raw)


def test_mangled_streams_fail_cleanly(raw):
    # Flipped bytes and cuts anywhere: a value or a ValueError, never a hang or another error.
    rng = random.Random(0)
    prefix = bytearray(raw[:20_000])
    for _ in range(200):
        data = bytearray(prefix)
        for _ in range(rng.randint(1, 3)):
            data[rng.randrange(8, len(data))] = rng.randrange(256)
        with pytest.raises(ValueError, match=r"^byte \d+: "):
            jl.loads(bytes(data[: rng.randrange(9, len(data))]), thesis_import.JULIA_TYPES)


def test_the_readers_docstring_example():
    assert doctest.testmod(jl).failed == 0
