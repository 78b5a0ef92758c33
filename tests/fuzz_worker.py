"""The fuzz suite's worker: runs one Python entry point per line of stdin and answers with
one line of JSON, so that a crash, an abort or an allocation past the memory limit kills this
process and not the test run (``tests/test_fuzz_api.py`` starts it and restarts it).

A request is ``{"entry": NAME, "args": {...}}``; an answer is ``{"outcome": "ok", "checks":
{...}}`` (invariants of a valid result, each ``true`` when it holds) or ``{"outcome":
"raised", "type": ..., "module": ..., "message": ...}``. Every exception is caught, a
``BaseException`` such as pyo3's ``PanicException`` included, and reported by type.
"""

import json
import sys
import tempfile
from pathlib import Path

import gymnasium as gym
import numpy as np
import tracesynth
from tracesynth import grid, karel, prior

MESSAGE_CHARS = 300
"""How much of an exception's message an answer carries."""


def parse(text, grammar):
    program = karel.parse(text, grammar=grammar)
    printed = str(program)
    tokens = program.to_tokens()
    return {
        "printed re-parses the same": str(karel.parse(printed, grammar=grammar)) == printed,
        "tokens re-parse the same": str(karel.parse(tokens, grammar=grammar)) == printed,
    }


def world(shape, **kwargs):
    w = karel.World(*shape, **kwargs)
    return {"ascii reads back": karel.World.from_ascii(w.to_ascii()).to_ascii() == w.to_ascii()}


def from_ascii(text):
    w = karel.World.from_ascii(text)
    ascii = w.to_ascii()
    return {"ascii reads back": karel.World.from_ascii(ascii).to_ascii() == ascii}


def run(program, world, semantics, trace):
    done = karel.run(karel.parse(program), karel.World.from_ascii(world), semantics, trace)
    ends = not trace or done.trace[-1].to_ascii() == done.final.to_ascii()
    return {"the trace ends at the final world": ends}


def dataset_load(text):
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "set.json"
        path.write_text(text, errors="surrogatepass")
        dataset = tracesynth.Dataset.load(path)
        again = Path(tmp) / "again.json"
        dataset.save(again)
        return {"a saved set loads back": len(tracesynth.Dataset.load(again)) == len(dataset)}


def dataset_generate(**kwargs):
    dataset = tracesynth.Dataset.generate(**kwargs)
    return {"at most per_depth per depth": len(dataset) <= kwargs.get("per_depth", 50) * 3}


def synthesize(problem, budget, config):
    p = tracesynth.Dataset.standard()[problem]
    result = tracesynth.synthesize(p, config, budget=budget, max_depth=6)
    return {
        "a program found is a string": result.program is None
        or isinstance(str(result.program), str)
    }


def env_steps(env_id, kwargs, seed, actions):
    env = gym.make(env_id, **kwargs)
    obs, _ = env.reset(seed=seed)
    inside = [env.observation_space.contains(obs)]
    rewards_finite = True
    for action in actions:
        if isinstance(env.action_space, gym.spaces.Discrete) and not _discrete(
            action, env.action_space.n
        ):
            env.step(action)
            return {"an action outside the space is rejected": False}
        obs, reward, terminated, truncated, _ = env.step(action)
        inside.append(env.observation_space.contains(obs))
        rewards_finite &= bool(np.isfinite(reward))
        if terminated or truncated:
            obs, _ = env.reset()
    env.close()
    return {"observations in the space": all(inside), "rewards are finite": rewards_finite}


def _discrete(action, n):
    """Whether ``action`` is one of a ``Discrete(n)`` space's actions: an integer (a bool or a
    float is not), from 0 to ``n - 1``."""
    whole = isinstance(action, (int, np.integer)) and not isinstance(action, bool)
    return whole and 0 <= action < n


def read_answer(text, grammar):
    program = tracesynth.read_answer(text, grammar=grammar)
    if program is None:
        return {}
    printed = str(program)
    return {"a program found re-parses": str(karel.parse(printed, grammar=grammar)) == printed}


def read_samples(text):
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "samples.jsonl"
        path.write_text(text, errors="surrogatepass")
        rows = prior.read_samples(path)
        for row in rows:
            answers = [prior.valid_unicode(str(c)) for c in row["completions"]]
            tracesynth.count_answers(answers)
        return {"rows are dicts": all(isinstance(r, dict) for r in rows)}


def grid_actions(program, state):
    actions = grid.program_actions(program, state)
    return {"actions are primitives": all(0 <= a < len(grid.ACTIONS) for a in actions)}


ENTRIES = {
    "parse": parse,
    "world": world,
    "from_ascii": from_ascii,
    "run": run,
    "dataset_load": dataset_load,
    "dataset_generate": dataset_generate,
    "synthesize": synthesize,
    "env_steps": env_steps,
    "read_answer": read_answer,
    "read_samples": read_samples,
    "grid_actions": grid_actions,
}


def answer(request):
    entry, args = ENTRIES[request["entry"]], request["args"]
    try:
        checks = entry(**args)
    except BaseException as e:  # noqa: BLE001 - a PanicException is a BaseException: report it
        message = str(e)
        return {
            "outcome": "raised",
            "type": type(e).__name__,
            "module": type(e).__module__,
            "message": message[:MESSAGE_CHARS],
            "message_chars": len(message),
        }
    return {"outcome": "ok", "checks": checks}


def main():
    for line in sys.stdin:
        reply = json.dumps(answer(json.loads(line)), ensure_ascii=True)
        sys.stdout.write(reply + "\n")
        sys.stdout.flush()


if __name__ == "__main__":
    main()
