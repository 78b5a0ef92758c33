"""The Python API of tracesynth.karel: construction, formats, errors, runs."""

import json
import pickle

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from tracesynth import karel


@st.composite
def worlds(draw):
    rows = draw(st.integers(1, 12))
    cols = draw(st.integers(1, 12))
    walls = np.array(draw(st.lists(st.booleans(), min_size=rows * cols, max_size=rows * cols)))
    walls = walls.reshape(rows, cols)
    hero = (draw(st.integers(0, rows - 1)), draw(st.integers(0, cols - 1)))
    walls[hero] = False
    counts = draw(st.lists(st.integers(0, 255), min_size=rows * cols, max_size=rows * cols))
    markers = np.where(walls, 0, np.array(counts).reshape(rows, cols)).astype(np.uint8)
    direction = draw(st.sampled_from("NESW"))
    bag = draw(st.integers(0, 2**32 - 1))
    return karel.World(
        rows, cols, walls=walls, markers=markers, hero=hero, direction=direction, bag=bag
    )


@settings(max_examples=300, deadline=None)
@given(worlds())
def test_ascii_and_json_round_trip(world):
    assert karel.World.from_ascii(world.to_ascii()) == world
    assert karel.World.from_json(world.to_json()) == world
    assert pickle.loads(pickle.dumps(world)) == world


@settings(max_examples=100, deadline=None)
@given(worlds())
def test_observation_is_one_hot_per_cell(world):
    obs = world.observation()
    assert obs.dtype == np.uint8
    assert obs.shape == (17, world.rows + 2, world.cols + 2)
    assert obs[:4].sum() == 1
    r, c = world.hero
    assert obs["NESW".index(world.direction), r + 1, c + 1] == 1
    assert (obs[5:16].sum(axis=0) == 1).all()
    np.testing.assert_array_equal(obs[4, 1:-1, 1:-1], world.walls.astype(np.uint8))
    assert obs[4, 0].all() and obs[4, -1].all() and obs[4, :, 0].all() and obs[4, :, -1].all()
    expected_counts = np.minimum(world.markers, 10)
    np.testing.assert_array_equal(obs[5:16, 1:-1, 1:-1].argmax(axis=0), expected_counts)
    assert (obs[16] == min(world.bag, 255)).all()
    assert world.observation("karel").shape[0] == 16


def test_world_accessors():
    world = karel.World.from_ascii("#####\n#.o##\n#v.2#\n#####\nbag: 4\n")
    assert (world.rows, world.cols) == (2, 3)
    assert world.hero == (1, 0)
    assert world.direction == "S"
    assert world.bag == 4
    np.testing.assert_array_equal(world.walls, [[False, False, True], [False, False, False]])
    np.testing.assert_array_equal(world.markers, [[0, 1, 0], [0, 0, 2]])


def test_arrays_are_fresh_copies():
    world = karel.World.random(4, 4, seed=1)
    original = world.markers.copy()
    markers = world.markers
    markers[:] = 7
    assert not np.shares_memory(world.markers, markers)
    np.testing.assert_array_equal(world.markers, original)
    assert not np.shares_memory(world.observation(), world.observation())


@pytest.mark.parametrize(
    "make",
    [
        lambda: karel.World(0, 3),
        lambda: karel.World(3, 256),
        lambda: karel.World(2, 2, hero=(2, 0)),
        lambda: karel.World(2, 2, walls=[[True, False], [False, False]], hero=(0, 0)),
        lambda: karel.World(2, 2, walls=[[False, True], [False, False]], markers=[[0, 1], [0, 0]]),
        lambda: karel.World(2, 2, markers=[[0, 256], [0, 0]]),
        lambda: karel.World(2, 2, markers=[[0, 1]]),
        lambda: karel.World(2, 2, direction="up"),
        lambda: karel.World.random(3, 3, wall_prob=1.5),
        lambda: karel.World.random(3, 3, markers=(5, 1)),
        lambda: karel.World.from_ascii("###\n#x#\n###\n"),
        lambda: karel.World.from_json('{"rows": 1}'),
        lambda: karel.parse("WHILE(frontIsClear move)"),
        lambda: karel.parse("move", grammar="python"),
        lambda: karel.run(karel.parse("move"), karel.World(1, 1), semantics="nope"),
        lambda: karel.random_program("thesis", max_depth=1),
    ],
)
def test_bad_input_raises_value_error(make):
    with pytest.raises(ValueError):
        make()


def test_parse_errors_carry_line_and_column():
    with pytest.raises(ValueError, match=r"line 2, column 5: expected"):
        karel.parse("(move;\n    jump)")


def test_random_worlds_are_seeded_and_keep_hero_and_markers_off_walls():
    for seed in range(200):
        a = karel.World.random(6, 6, wall_prob=0.3, markers=(1, 5), seed=seed)
        assert a == karel.World.random(6, 6, wall_prob=0.3, markers=(1, 5), seed=seed)
        assert not a.walls[a.hero]
        assert (a.markers[a.walls] == 0).all()
        assert 1 <= a.markers.sum() <= 5
    assert karel.World.random(seed=1) != karel.World.random(seed=2)


def test_depth_counts_nodes_on_the_longest_path_as_the_thesis_does():
    # Start > Block=Action > move.
    assert karel.parse("move").depth == 3
    # The thesis' depth-6 problems: Start(Block=(A; Block=(A; Block=(A; Block=A)))), 9 nodes.
    four = karel.parse("(pickMarker; move; putMarker; turnLeft)")
    assert (four.depth, four.size) == (6, 9)
    # Start > Block=ControlFlow > WHILE > Block=Action > move, and frontIsClear at depth 4.
    assert karel.parse("WHILE(frontIsClear, move)").depth == 5


@pytest.mark.parametrize("grammar", ["thesis", "karel", "karel-for-synthesis"])
def test_random_programs_print_and_parse_back(grammar):
    for seed in range(300):
        program = karel.random_program(grammar, max_depth=9, seed=seed)
        assert program.depth <= 9
        assert karel.parse(str(program), grammar=grammar) == program
        assert karel.parse(program.to_tokens(), grammar=grammar) == program
        assert pickle.loads(pickle.dumps(program)) == program


def test_run_returns_trace_and_counts():
    world = karel.World.from_ascii("######\n#>o..#\n######\n")
    program = karel.parse("WHILE(frontIsClear, (move; IF(markersPresent, pickMarker)))")
    run = karel.run(program, world)
    assert run.outcome == "finished" and run.reason is None
    assert [w.hero for w in run.trace] == [(0, 0), (0, 1), (0, 1), (0, 2), (0, 3)]
    assert run.trace[2].bag == 1
    assert run.final == run.trace[-1]
    assert run.actions == 4
    assert run.condition_checks == 4 + 3
    assert world.hero == (0, 0), "the input world is not changed"
    assert karel.run(program, world, trace=False).trace == []


def test_crash_and_limit_outcomes():
    world = karel.World.from_ascii("####\n#>.#\n####\n")
    crash = karel.run(
        karel.parse("(move; move)", grammar="karel-for-synthesis"),
        world,
        semantics="karel-for-synthesis",
    )
    assert (crash.outcome, crash.reason) == ("crashed", "move into wall")
    assert crash.final.hero == (0, 1)
    limit = karel.run(
        karel.parse("WHILE(noMarkersPresent, turnLeft)", grammar="karel"), world, semantics="karel"
    )
    assert (limit.outcome, limit.reason) == ("limit", "statement-call limit")
    assert limit.actions == 51


def test_cli_json_output_is_parseable(capsys):
    from tracesynth.cli import main

    assert main(["karel", "run", "--json", "--random", "--seed", "3"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["outcome"] == "finished"
    assert len(result["trace"]) >= 1
