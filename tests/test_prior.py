"""HYSYNTH priors from LLMs: prompts, the OpenAI-compatible client against a loopback
chat-completions server over real sockets, the samples cache, parsing and counting."""

from __future__ import annotations

import json
import logging
import time
import traceback

import pytest
import tracesynth
from chat_server import ChatServer
from tracesynth import prior
from tracesynth.cli import main

SECRET = "sk-test-0123456789-SECRET"


@pytest.fixture(scope="module")
def small():
    return tracesynth.Dataset.generate(depths=[6, 7], per_depth=2, seed=3)


@pytest.fixture(autouse=True)
def api_key(monkeypatch):
    monkeypatch.setenv("TRACESYNTH_TEST_KEY", SECRET)


def config(server, **kw) -> prior.LLMConfig:
    kw.setdefault("n", 3)
    kw.setdefault("retries", 2)
    kw.setdefault("timeout", 5.0)
    return prior.LLMConfig(
        model="test-model", base_url=server.url, api_key_env="TRACESYNTH_TEST_KEY", **kw
    )


# Prompts


def test_the_karel_prompt_holds_the_grammar_and_every_state(small):
    problem = small[0]
    text = prior.karel_prompt(problem)
    assert "{GRAMMAR_BLOCK}" not in text and "{EXAMPLES_BLOCK}" not in text
    assert "Block = (Action; Block)" in text and "INT = |(1:5)" in text
    assert "Output ONLY one program in the target DSL" in text
    for _start, trace, _end in problem.examples:
        for state in trace:
            assert state.to_ascii().rstrip() in text
    assert text.count("## Example") == len(problem.examples)
    capped = prior.karel_prompt(problem, max_states=0)
    assert "Intermediate state 1:" not in capped
    longest = max(len(t) - 2 for _, t, _ in problem.examples)
    assert f"({longest} more intermediate states not shown)" in capped


def test_templates_are_files_a_user_can_replace(small, tmp_path):
    mine = tmp_path / "mine.txt"
    mine.write_text("G:\n{GRAMMAR_BLOCK}\nE:\n{EXAMPLES_BLOCK}\n")
    text = prior.karel_prompt(small[0], template=mine)
    assert text.startswith("G:\nStart = Block") and "## Example 1" in text
    (tmp_path / "bad.txt").write_text("no placeholders")
    with pytest.raises(ValueError, match="EXAMPLES_BLOCK"):
        prior.karel_prompt(small[0], template=tmp_path / "bad.txt")
    sygus = prior.sygus_prompt("(Start Int (x 1))", "f(1) = 2")
    assert "[GRAMMAR]\n(Start Int (x 1))" in sygus and "[EXAMPLES]\nf(1) = 2" in sygus


# The client


def test_answers_come_back_with_the_parameters_and_key_sent(monkeypatch):
    with ChatServer() as server:
        answers = prior.complete("the prompt", config(server, temperature=0.3, max_tokens=77))
    assert answers == ["answer 0", "answer 1", "answer 2"]
    (request,) = server.requests
    body = request["body"]
    assert body["model"] == "test-model" and body["n"] == 3
    assert body["temperature"] == 0.3 and body["max_tokens"] == 77
    assert body["messages"] == [{"role": "user", "content": "the prompt"}]
    headers = {k.lower(): v for k, v in request["headers"].items()}
    assert headers["authorization"] == f"Bearer {SECRET}"


def test_servers_that_return_fewer_choices_are_asked_for_the_rest():
    with ChatServer() as server:
        server.default = ("ok", 1)
        answers = prior.complete("p", config(server, n=3))
    assert len(answers) == 3
    assert [r["body"]["n"] for r in server.requests] == [3, 2, 1]


def test_429_is_retried_after_the_retry_after_delay():
    with ChatServer() as server:
        server.script = [("status", 429, {"Retry-After": "1"})]
        answers = prior.complete("p", config(server))
    assert len(answers) == 3 and len(server.requests) == 2
    gap = server.requests[1]["time"] - server.requests[0]["time"]
    assert gap >= 0.95, f"Retry-After: 1 honoured, waited {gap:.2f} s"


def test_500_is_retried_and_reported_once_retries_are_spent():
    with ChatServer() as server:
        server.script = [("status", 500, {})]
        assert len(prior.complete("p", config(server))) == 3
        assert len(server.requests) == 2
        server.default = ("status", 503, {})
        with pytest.raises(prior.LLMError, match="answered 503"):
            prior.complete("p", config(server, retries=1))
        assert len(server.requests) == 2 + 2


def test_malformed_json_is_retried_then_reported():
    with ChatServer() as server:
        server.script = [("malformed",)]
        assert len(prior.complete("p", config(server))) == 3
        server.default = ("malformed",)
        with pytest.raises(prior.LLMError, match="malformed"):
            prior.complete("p", config(server, retries=1))


def test_a_response_slower_than_the_timeout_is_retried_then_reported():
    with ChatServer() as server:
        server.script = [("slow", 2.0)]
        start = time.monotonic()
        assert len(prior.complete("p", config(server, timeout=0.5))) == 3
        assert time.monotonic() - start >= 0.5 and len(server.requests) == 2
        server.default = ("slow", 2.0)
        with pytest.raises(prior.LLMError, match="no answer within 0.5 s"):
            prior.complete("p", config(server, timeout=0.5, retries=0))


def test_a_dropped_connection_is_retried_then_reported():
    with ChatServer() as server:
        server.script = [("drop",)]
        assert len(prior.complete("p", config(server))) == 3
        server.default = ("drop",)
        with pytest.raises(prior.LLMError, match="cannot reach"):
            prior.complete("p", config(server, retries=1))


def test_requests_in_flight_stay_under_the_concurrency_limit(small, tmp_path):
    with ChatServer(delay=0.3) as server:
        prior.sample(
            [small[i] for i in range(4)],
            tmp_path / "s.jsonl",
            config(server, concurrency=2),
            progress=False,
        )
    assert len(server.requests) == 4 and server.max_in_flight == 2


def test_the_api_key_is_never_printed_or_written(small, tmp_path, capfd):
    out = tmp_path / "s.jsonl"
    small.save(tmp_path / "set.json")
    with ChatServer() as server:
        server.default = ("status", 401, {})
        argv = [
            "prior",
            "sample",
            "--out",
            str(out),
            "--model",
            "m",
            "--base-url",
            server.url,
            "--api-key-env",
            "TRACESYNTH_TEST_KEY",
            "--retries",
            "0",
            "-n",
            "2",
            "--dataset",
            str(tmp_path / "set.json"),
        ]
        assert main(argv + ["--problems", small.ids[0]]) == 2
        server.default = ("ok",)
        assert main(argv) == 0
    captured = capfd.readouterr()
    assert "is TRACESYNTH_TEST_KEY set?" in captured.err
    assert SECRET not in captured.out + captured.err
    assert SECRET not in out.read_text()


# The samples file as a cache


def test_a_rerun_costs_nothing_and_other_settings_are_refused(small, tmp_path):
    out = tmp_path / "s.jsonl"
    problems = [small[i] for i in range(len(small))]
    with ChatServer() as server:
        run = prior.sample(problems, out, config(server), progress=False)
        assert (run.asked, run.cached, len(server.requests)) == (4, 0, 4)
        rows = prior.read_samples(out)
        assert sorted(r["problem"] for r in rows) == sorted(small.ids)
        assert all(r["model"] == "test-model" and len(r["completions"]) == 3 for r in rows)
        again = prior.sample(problems, out, config(server), progress=False)
        assert (again.asked, again.cached, len(server.requests)) == (0, 4, 4)
        with pytest.raises(prior.LLMError, match="another prompt, model or parameters"):
            prior.sample(problems, out, config(server, temperature=0.1), progress=False)
        with pytest.raises(prior.LLMError, match="another prompt"):
            prior.sample(problems, out, config(server), max_states=1, progress=False)


def test_an_interrupted_run_resumes_without_losing_or_duplicating(small, tmp_path):
    out = tmp_path / "s.jsonl"
    problems = [small[i] for i in range(len(small))]
    with ChatServer() as server:
        prior.sample(problems[:2], out, config(server), progress=False)
        text = out.read_text()
        out.write_text(text[: len(text) - 15])  # killed while writing the second line
        run = prior.sample(problems, out, config(server), progress=False)
    assert (run.asked, run.cached) == (3, 1)
    ids = [r["problem"] for r in prior.read_samples(out)]
    assert sorted(ids) == sorted(small.ids) and len(ids) == 4


def test_failed_problems_are_reported_after_the_others_are_written(small, tmp_path):
    out = tmp_path / "s.jsonl"
    problems = [small[i] for i in range(len(small))]
    with ChatServer() as server:
        server.script = [("status", 500, {})] * 3
        with pytest.raises(prior.LLMError, match="1 of 4 problems failed"):
            prior.sample(problems, out, config(server, retries=2, concurrency=1), progress=False)
        assert len(prior.read_samples(out)) == 3
        run = prior.sample(problems, out, config(server), progress=False)
    assert (run.asked, run.cached) == (1, 3)


# Parsing and counting


def test_messy_answers_are_read_through_the_python_api():
    corpus = {
        "```karel\nWHILE(frontIsClear, move)\n```\nThis walks to the wall.": (
            "WHILE(frontIsClear, move)"
        ),
        "Sure. The program is: (Move(); turnleft; putMarker;)": "(move; turnLeft; putMarker)",
        "move\nmove\npickMarker": "(move; move; pickMarker)",
        "REPEAT(R=2, (putMarker; move)) -- it repeats twice": "REPEAT(R=2, (putMarker; move))",
    }
    for answer, expected in corpus.items():
        program = tracesynth.read_answer(answer)
        assert program is not None and str(program) == expected, answer
    for unreadable in ["WHILE(frontIsClear, (move", "WHILE(frontIsClear, fly)", "I give up."]:
        assert tracesynth.read_answer(unreadable) is None
    counts = tracesynth.count_answers(["move", "WHILE(frontIsClear, (move", "I give up."])
    assert (counts.answers, counts.parsed) == (3, 1)
    rules = counts.rules
    per_rule = {name: sum(row[i] for row in counts.rows) for i, name in enumerate(rules)}
    # "move" parsed: Start, Block=Action, move. The truncated answer names WHILE,
    # frontIsClear and move, one use each spread over depths 1-8; the prose names nothing.
    assert per_rule["move"] == pytest.approx(2.0)
    assert per_rule["WHILE"] == pytest.approx(1.0) and per_rule["Start"] == 1.0
    assert sum(per_rule.values()) == pytest.approx(6.0)


def _reference_server(dataset, wrap):
    """A server that answers each problem's prompt with its reference program, wrapped."""
    reference = {
        prior.karel_prompt(dataset[i]): str(dataset[i].program) for i in range(len(dataset))
    }
    return ChatServer(answer=lambda prompt, i: wrap(reference[prompt], i))


def test_sample_build_and_bench_run_the_hysynth_rows_end_to_end(small, tmp_path, capfd):
    samples = tmp_path / "samples.jsonl"
    data = tmp_path / "set.json"
    small.save(data)

    def wrap(program: str, i: int) -> str:
        return [f"```\n{program}\n```", f"Here it is:\n{program}\nDone.", "no idea"][i % 3]

    with _reference_server(small, wrap) as server:
        argv = [
            "prior",
            "sample",
            "--dataset",
            str(data),
            "--out",
            str(samples),
            "--model",
            "ref",
            "--base-url",
            server.url,
            "-n",
            "3",
            "--api-key-env",
            "TRACESYNTH_TEST_KEY",
            "--quiet",
        ]
        assert main(argv) == 0
    assert (
        main(
            [
                "prior",
                "build",
                str(samples),
                "--dataset",
                str(data),
                "--out",
                str(tmp_path / "counts.json"),
            ]
        )
        == 0
    )
    out = capfd.readouterr().out
    assert "parse rate: mean 0.67 over 4 problems" in out and "depth 1: Start 1.00" in out
    assert ", ".join(f"{pid} 2/3" for pid in small.ids) in out
    # The file says where its rows start: the root, at depth 1.
    assert json.loads((tmp_path / "counts.json").read_text())["first_row_depth"] == 1
    loaded = prior.load(tmp_path / "counts.json")
    built = prior.build(samples, small)
    assert {k: v.rows for k, v in loaded.items()} == {k: v.rows for k, v in built.items()}
    problem = small[0]
    result = tracesynth.synthesize(
        problem, config="hysynth+depth", prior=loaded[problem.id], budget=20_000
    )
    assert result.solved
    with pytest.raises(ValueError, match="takes no prior"):
        tracesynth.synthesize(problem, config="baseline", prior=loaded[problem.id])
    results = tmp_path / "r.jsonl"
    assert (
        main(
            [
                "bench",
                "run",
                "--dataset",
                str(data),
                "--out",
                str(results),
                "--configs",
                "all",
                "--prior-samples",
                str(samples),
                "--budget",
                "20000",
                "--max-size",
                "14",
                "--quiet",
            ]
        )
        == 0
    )
    rows = [json.loads(line) for line in results.read_text().splitlines()]
    hysynth = [r for r in rows if r["config"]["name"].startswith("hysynth")]
    assert len(hysynth) == 8 * 4
    assert all(
        r["prior"]["kind"] == "llm-samples" and r["prior"]["models"] == ["ref"] for r in hysynth
    )
    assert all(r["prior_parse_rate"] == pytest.approx(2 / 3) for r in hysynth)
    assert sum(r["solved"] for r in hysynth if r["config"]["name"] == "hysynth+depth") == 4
    assert main(["bench", "report", str(results), "--out", str(tmp_path / "rep")]) == 0
    assert (
        "hysynth+depth, LLM samples samples.jsonl (ref), budget 20000, size 14"
        in (tmp_path / "rep" / "report.md").read_text()
    )
    with pytest.raises(ValueError, match="not both"):
        tracesynth.bench(small, ["hysynth"], results, prior="stand-in", prior_samples=samples)


def test_without_the_openai_package_the_error_says_what_to_install(monkeypatch):
    monkeypatch.setitem(__import__("sys").modules, "openai", None)
    cfg = prior.LLMConfig(model="m", base_url="http://127.0.0.1:9/v1")
    with pytest.raises(prior.LLMError, match=r"pip install 'tracesynth\[llm\]'"):
        prior.complete("p", cfg)


# The key stays out of everything we relay (issue 15, defect 7)


def _secret_free(text: str) -> None:
    assert SECRET not in text
    assert prior.REDACTED in text, "the redaction says where the key was"


def test_redaction_replaces_the_key_and_every_bearer_credential():
    text = f"key {SECRET}; Authorization: Bearer other-token-42, authorization: bearer x"
    assert prior.redact(text, SECRET) == (
        "key [redacted]; Authorization: Bearer [redacted], authorization: Bearer [redacted]"
    )
    assert prior.redact("no key here", SECRET) == "no key here"
    assert prior.redact("EMPTY", None) == "EMPTY"


@pytest.mark.parametrize(
    "script",
    [[("echo", 401)], [("echo", 500)] * 3, [("slow", 2.0), ("echo", 403)]],
    ids=["401", "500 after retries", "timeout then 403"],
)
def test_an_error_body_that_echoes_the_key_is_relayed_redacted(script, caplog):
    caplog.set_level(logging.DEBUG)
    with ChatServer() as server:
        server.script = list(script)
        with pytest.raises(prior.LLMError) as error:
            prior.complete("p", config(server, timeout=0.5))
        assert len(server.requests) == len(script), "the script ran to its error"
    assert f"answered {script[-1][1]}" in str(error.value)
    _secret_free(str(error.value))
    _secret_free(repr(error.value))
    _secret_free("".join(traceback.format_exception(error.value)))
    assert "HTTP Request: POST" in caplog.text, "the client's log was captured"
    assert SECRET not in caplog.text


def test_answers_that_echo_the_key_are_written_redacted(small, tmp_path):
    out = tmp_path / "s.jsonl"
    with ChatServer() as server:
        server.default = ("echo", 200)
        answers = prior.complete("p", config(server, n=2))
        prior.sample([small[0]], out, config(server, n=2), progress=False)
    assert answers == [
        f"Incorrect API key provided: {prior.REDACTED}. You sent Authorization: Bearer "
        f"{prior.REDACTED} (answer {i})"
        for i in range(2)
    ]
    _secret_free(out.read_text())


def test_the_command_line_prints_an_echoed_key_redacted(small, tmp_path, capfd):
    out = tmp_path / "s.jsonl"
    small.save(tmp_path / "set.json")
    with ChatServer() as server:
        server.default = ("echo", 401)
        argv = ["prior", "sample", "--out", str(out), "--model", "m", "--base-url", server.url]
        argv += ["--api-key-env", "TRACESYNTH_TEST_KEY", "--retries", "0", "-n", "2"]
        assert main([*argv, "--dataset", str(tmp_path / "set.json")]) == 2
    captured = capfd.readouterr()
    assert "answered 401 (is TRACESYNTH_TEST_KEY set?)" in captured.err
    _secret_free(captured.err)
    assert SECRET not in captured.out + out.read_text()


# prior build is linear in the answers (issue 15, defect 5)


class _CountedRows:
    """Counts that count how often their rows are read: each read converts every row from
    Rust."""

    def __init__(self, counts):
        self._counts = counts
        self.reads = 0

    @property
    def rows(self):
        self.reads += 1
        return self._counts.rows

    def __getattr__(self, name):
        return getattr(self._counts, name)


def test_the_summary_reads_each_problems_rows_once():
    longest = "(" + "; ".join(["move"] * 1024) + ")"
    counts = {
        "flat": _CountedRows(tracesynth.count_answers(["move"])),
        "deep": _CountedRows(tracesynth.count_answers([longest])),
    }
    text = prior.summary(counts, top=2)
    assert [c.reads for c in counts.values()] == [1, 1], "not once per depth"
    # "move" is Start, Block=Action, move; the sequence nests Block=(Action; Block) 1,024
    # deep, its 1,024th statement a Block=Action at depth 1025 and its move at depth 1026.
    assert "depth 2: Block=Action 0.50, Block=(Action; Block) 0.50" in text
    assert "depth 3: move 0.67, Block=(Action; Block) 0.33" in text
    assert text.endswith("depth 1025: Block=Action 0.50, move 0.50\ndepth 1026: move 1.00")
