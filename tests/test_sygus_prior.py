"""HYSYNTH for SyGuS end to end over real HTTP: ``prior sample --dataset sygus`` asks a
loopback chat-completions server with each problem's Appendix A.2 prompt, ``prior build``
counts the answers read as s-expressions, and ``bench run --prior-samples`` runs the HYSYNTH
rows on those counts for the problems selected."""

from __future__ import annotations

import json

import pytest
import tracesynth
from chat_server import ChatServer
from tracesynth import sygus
from tracesynth.cli import main

SET = tracesynth.SygusSet.euphony("smtlib")
# Three problems whose grammar holds the answers' term: one String parameter, a String
# result, str.++, str.at and the constant 0.
IDS = [
    pid
    for pid in SET.ids
    if [sort for _, sort in SET[pid].params] == ["String"]
    and SET[pid].sort == "String"
    and all(op in SET[pid].grammar_text for op in ("(str.++ ", "(str.at ", " 0 "))
][:3]


def _answer(prompt: str, i: int) -> str:
    """Answer ``i`` to a prompt: a term over the problem's parameter, fenced, in prose, as a
    ``define-fun``, or none, so that two of every three answers hold a term."""
    [problem] = [SET[pid] for pid in IDS if sygus.prompt(SET[pid]) == prompt]
    arg = problem.params[0][0]
    term = f"(str.++ {arg} (str.at {arg} 0))"
    return [
        f"```lisp\n{term}\n```",
        f"(define-fun f (({arg} String)) String {term})",
        "I cannot solve this.",
    ][i % 3]


def test_sample_build_and_the_hysynth_rows(tmp_path, capfd):
    samples = tmp_path / "samples.jsonl"
    with ChatServer(answer=_answer) as server:
        argv = ["prior", "sample", "--dataset", "sygus", "--problems", *IDS]
        argv += ["--out", str(samples), "--model", "m", "--base-url", server.url, "-n", "3"]
        assert main([*argv, "--api-key-env", "TRACESYNTH_TEST_KEY", "--quiet"]) == 0
        prompts = [r["body"]["messages"][-1]["content"] for r in server.requests]
    assert sorted(prompts) == sorted(sygus.prompt(SET[pid]) for pid in IDS)
    rows = [json.loads(line) for line in samples.read_text().splitlines()]
    assert sorted(r["problem"] for r in rows) == sorted(IDS)

    assert main(["prior", "build", str(samples), "--dataset", "sygus"]) == 0
    out = capfd.readouterr().out
    assert "parse rate: mean 0.67 over 3 problems" in out, out

    results = tmp_path / "r.jsonl"
    argv = ["bench", "run", "--dataset", "sygus", "--configs", "hysynth", "baseline"]
    argv += ["--prior-samples", str(samples), "--problems", *IDS, "--budget", "2000"]
    assert main([*argv, "--out", str(results), "--quiet"]) == 0
    got = [json.loads(line) for line in results.read_text().splitlines()]
    assert sorted((r["problem"], r["config"]["name"]) for r in got) == sorted(
        (f"smtlib/{pid}", c) for pid in IDS for c in ("hysynth", "baseline")
    )
    for row in got:
        if row["config"]["name"] == "hysynth":
            assert row["prior"]["kind"] == "llm-samples" and row[
                "prior_parse_rate"
            ] == pytest.approx(2 / 3)
        else:
            assert row["prior"] is None


def test_the_counts_favour_the_rules_the_answers_use(tmp_path):
    samples = tmp_path / "samples.jsonl"
    with ChatServer(answer=_answer) as server:
        config = tracesynth.prior.LLMConfig(model="m", base_url=server.url, n=3)
        problems = [SET[pid] for pid in IDS]
        tracesynth.prior.sample(problems, samples, config, prompt=sygus.prompt, progress=False)
    counts = tracesynth.prior.build(samples, SET)
    assert sorted(counts) == sorted(IDS)
    for pid in IDS:
        first = counts[pid].rows[0]
        # Both parsed answers are rooted in str.++ under Start, so depth 1's uses are all
        # Start's and depth 2's mass is on str.++, not spread over the other rules.
        assert sum(first) == pytest.approx(max(first))
        assert counts[pid].parse_rate == pytest.approx(2 / 3)


def test_counts_files_keep_each_problems_own_grammar(tmp_path):
    samples = tmp_path / "samples.jsonl"
    with ChatServer(answer=_answer) as server:
        config = tracesynth.prior.LLMConfig(model="m", base_url=server.url, n=3)
        tracesynth.prior.sample(
            [SET[pid] for pid in IDS], samples, config, prompt=sygus.prompt, progress=False
        )
    counts = tracesynth.prior.build(samples, SET)
    tracesynth.prior.save(counts, tmp_path / "counts.json")
    loaded = tracesynth.prior.load(tmp_path / "counts.json")
    for pid in IDS:
        assert loaded[pid].rules == counts[pid].rules and loaded[pid].rows == counts[pid].rows
        assert (loaded[pid].answers, loaded[pid].parsed) == (3, 2)
