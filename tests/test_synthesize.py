"""tracesynth.synthesize on Karel demonstrations, checked by the interpreter itself."""

import json

import pytest
import tracesynth
from tracesynth import karel


def demonstrations(reference, seeds, bag=10, grammar="thesis"):
    program = karel.parse(reference, grammar=grammar)
    examples = []
    for seed in seeds:
        world = karel.World.random(6, 6, seed=seed).with_bag(bag)
        run = karel.run(program, world)
        examples.append((world, run.trace, run.final))
    return examples


def reproduces(program, examples):
    return all(
        karel.run(program, world).trace == trace and karel.run(program, world).final == output
        for world, trace, output in examples
    )


@pytest.mark.parametrize("config", tracesynth.configs()[:5])
@pytest.mark.parametrize(
    "reference",
    ["WHILE(frontIsClear, (putMarker; move))", "(move; (turnLeft; move))", "REPEAT(R=2, move)"],
)
def test_every_prior_free_configuration_solves_small_problems(config, reference):
    examples = demonstrations(reference, range(5))
    result = tracesynth.synthesize(tracesynth.Problem(examples), config=config)
    assert result.solved, result
    assert result.stats["stop"] == "solved"
    assert reproduces(result.program, examples), str(result.program)
    assert 1 <= result.stats["enumerated"] <= 100_000
    assert result.stats["config"]["name"] == config


def test_default_configuration_and_config_objects_round_trip():
    examples = demonstrations("(putMarker; (move; putMarker))", range(3))
    problem = tracesynth.Problem(examples)
    default = tracesynth.synthesize(problem)
    assert default.stats["config"]["name"] == "signatures"
    assert default.stats["equivalence"] == "trace"
    again = tracesynth.synthesize(problem, config=default.stats["config"])
    assert str(again.program) == str(default.program)
    assert again.stats["enumerated"] == default.stats["enumerated"], "deterministic"
    assert json.dumps(default.stats["config"])


def test_budget_and_stop_reasons():
    examples = demonstrations("REPEAT(R=4, (putMarker; (move; (turnLeft; move))))", [3, 4])
    problem = tracesynth.Problem(examples)
    result = tracesynth.synthesize(problem, config="baseline", budget=50)
    assert not result.solved and result.program is None
    assert (result.stats["stop"], result.stats["enumerated"]) == ("budget_spent", 50)
    tiny = tracesynth.synthesize(problem, config="baseline", max_depth=3)
    assert tiny.stats["stop"] == "space_exhausted"
    timed = tracesynth.synthesize(problem, config="baseline", time_limit=0.0)
    assert timed.stats["stop"] == "time_limit"


def test_thesis_beam_and_observational_equivalence():
    examples = demonstrations("(turnLeft; (turnLeft; WHILE(frontIsClear, move)))", range(5))
    problem = tracesynth.Problem(examples)
    plain = tracesynth.synthesize(problem, config="baseline")
    beam = tracesynth.synthesize(problem, config="baseline", beam=10)
    thesis = {"width": 10, "nodes_per_depth": 2, "max_shape_depth": 9, "tie_seed": 0}
    assert beam.stats["config"]["beam"] == thesis
    seeded = tracesynth.synthesize(problem, config="baseline", beam=10, tie_seed=3)
    assert seeded.stats["config"]["beam"] == {**thesis, "tie_seed": 3}
    with pytest.raises(ValueError, match="give a beam width"):
        tracesynth.synthesize(problem, config="baseline", tie_seed=3)
    same = tracesynth.synthesize(problem, config=beam.stats["config"])
    assert (str(same.program), same.stats["enumerated"]) == (
        str(beam.program),
        beam.stats["enumerated"],
    )
    pruned = tracesynth.synthesize(problem, config="baseline", equivalence=True)
    assert pruned.stats["config"]["equivalence"] == "Observational"
    assert plain.stats["config"]["equivalence"] == "Off"
    assert (plain.stats["equivalent"], plain.stats["pruned"]) == (0, 0)
    for result in (plain, beam, pruned):
        assert result.solved and reproduces(result.program, examples), result
    assert pruned.stats["pruned"] > 0
    assert pruned.stats["enumerated"] < plain.stats["enumerated"]
    # A beam of one shape per step drops too much to find a loop-free 9-action program.
    hard = tracesynth.Problem(demonstrations("REPEAT(R=3, (putMarker; (move; turnLeft)))", [3, 4]))
    narrow = tracesynth.synthesize(hard, config="baseline", beam=1)
    assert narrow.stats["stop"] == "space_exhausted"


def test_output_mode_accepts_a_different_path():
    examples = demonstrations("(turnLeft; (turnLeft; turnLeft))", [1, 2])
    result = tracesynth.synthesize(tracesynth.Problem(examples, match="output"), config="baseline")
    assert str(result.program) == "turnRight"


@pytest.mark.parametrize(
    "make",
    [
        lambda ex: tracesynth.Problem([]),
        lambda ex: tracesynth.Problem([(ex[0][0], ex[0][1][1:], ex[0][2])]),
        lambda ex: tracesynth.Problem([(ex[0][0], ex[0][1][:-1], ex[0][2])]),
        lambda ex: tracesynth.Problem(ex, grammar="lisp"),
        lambda ex: tracesynth.Problem(ex, match="fuzzy"),
        lambda ex: tracesynth.synthesize(tracesynth.Problem(ex), config="nope"),
        lambda ex: tracesynth.synthesize(tracesynth.Problem(ex), config="hysynth"),
        lambda ex: tracesynth.synthesize(
            tracesynth.Problem(ex), config={"name": "x", "probee": None}
        ),
        lambda ex: tracesynth.synthesize(tracesynth.Problem(ex), time_limit=-1.0),
        lambda ex: tracesynth.synthesize(tracesynth.Problem(ex), max_depth=0),
        lambda ex: tracesynth.synthesize(tracesynth.Problem(ex), max_depth=100_000),
        lambda ex: tracesynth.synthesize(tracesynth.Problem(ex), beam=0),
    ],
)
def test_bad_input_raises_value_error(make):
    examples = demonstrations("(move; putMarker)", [1])
    with pytest.raises(ValueError):
        make(examples)


def test_equivalence_modes_fallbacks_and_the_stop_reason_in_words():
    examples = demonstrations("(putMarker; (move; putMarker))", range(3))
    problem = tracesynth.Problem(examples)
    modes = [("trace", "trace"), ("observational", "observational"), ("off", "off")]
    for value, ran in modes + [(True, "observational"), (False, "off")]:
        result = tracesynth.synthesize(problem, config="baseline", equivalence=value)
        assert result.solved and result.stats["equivalence"] == ran, (value, result)
    # Signatures need whole traces matched exactly; with outputs only the search says it fell
    # back.
    outputs = tracesynth.Problem(examples, match="output")
    assert tracesynth.synthesize(outputs).stats["equivalence"] == "observational"
    with pytest.raises(ValueError, match="equivalence must be"):
        tracesynth.synthesize(problem, equivalence="fast")
    spent = tracesynth.synthesize(problem, config="baseline", budget=2)
    assert spent.stats["stop"] == "budget_spent"
    assert spent.stats["stop_reason"] == "the budget of 2 programs was spent"
    assert "signatures" in tracesynth.configs()
