"""``tracesynth prior prompt | sample | build``: the HYSYNTH rows' prior from an LLM."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from tracesynth import prior, sygus
from tracesynth.cli.common import (
    SHIPPED,
    SYGUS,
    natural,
    problem_by_id,
    problems_by_id,
    shipped_or_file,
    sygus_set,
)


def _sygus_template(args: argparse.Namespace) -> str:
    """The SyGuS prompt's template: Appendix A.2's ('sygus') unless one is given."""
    return "sygus" if args.template == "karel" else args.template


def _sygus_problems(ids: list[str] | None) -> list:
    """The shipped SyGuS problems with these ids (all without ids); the prompts and answers
    are the same under either semantics, so the set is read under SMT-LIB's."""
    data = sygus_set(SYGUS, "smtlib")
    for pid in ids or []:
        if pid not in data.ids:
            raise ValueError(f"no SyGuS problem {pid!r} (the first is {data.ids[0]!r})")
    return [data[pid] for pid in ids] if ids else [data[pid] for pid in data.ids]


def _sygus_prompt(args: argparse.Namespace) -> str:
    """A shipped SyGuS problem's prompt (Appendix A.2)."""
    [problem] = _sygus_problems([args.problem])
    return sygus.prompt(problem, _sygus_template(args))


def _cmd_prior_prompt(args: argparse.Namespace) -> int:
    if args.dataset == SYGUS:
        print(_sygus_prompt(args))
        return 0
    problem = problem_by_id(shipped_or_file(args.dataset), args.problem)
    print(prior.karel_prompt(problem, args.template, args.max_states))
    return 0


def _cmd_prior_sample(args: argparse.Namespace) -> int:
    config = prior.LLMConfig(
        model=args.model,
        base_url=args.base_url,
        n=args.n,
        temperature=args.temperature,
        max_tokens=args.max_tokens,
        timeout=args.timeout,
        retries=args.retries,
        concurrency=args.concurrency,
        api_key_env=args.api_key_env,
    )
    if args.dataset == SYGUS:
        problems = _sygus_problems(args.problems)
        template = _sygus_template(args)
        prompt = lambda problem: sygus.prompt(problem, template)  # noqa: E731
    else:
        problems = problems_by_id(shipped_or_file(args.dataset), args.problems)
        prompt = None
    try:
        run = prior.sample(
            problems,
            args.out,
            config,
            template=args.template,
            max_states=args.max_states,
            progress=not args.quiet,
            prompt=prompt,
        )
    except prior.LLMError as error:
        print(f"tracesynth: error: {error}", file=sys.stderr)
        return 2
    print(f"{args.out}: {run.asked} problems asked, {run.cached} already there")
    return 0


def _cmd_prior_build(args: argparse.Namespace) -> int:
    data = sygus_set(SYGUS, "smtlib") if args.dataset == SYGUS else shipped_or_file(args.dataset)
    counts = prior.build(args.samples, data)
    print(prior.summary(counts, args.top))
    if args.out:
        prior.save(counts, args.out, samples=str(args.samples))
        print(f"wrote {args.out}")
    return 0


def add_commands(commands) -> None:
    prior_cmd = commands.add_parser(
        "prior",
        help="HYSYNTH priors from an LLM: prompts, samples, counts",
        description="Make the HYSYNTH rows' prior from an LLM (thesis 5.1).",
    )
    sub = prior_cmd.add_subparsers(dest="prior_command", required=True, metavar="COMMAND")
    prompt = sub.add_parser(
        "prompt",
        help="print the prompt of one problem",
        description="Print the thesis' prompt (Appendix A.1) filled from one problem; with "
        "--dataset sygus, its SyGuS prompt (Appendix A.2) for one of the 100 SyGuS problems.",
    )
    prompt.add_argument("problem", help="a problem id")
    sample = sub.add_parser(
        "sample",
        help="ask an OpenAI-compatible endpoint for answers per problem",
        description="Ask an OpenAI-compatible chat-completions endpoint for N answers to each "
        "problem's prompt, appending them to --out (JSONL). The file is the cache: problems "
        "whose prompt, model and parameters it holds are skipped, so a rerun resumes. The API "
        "key is read from the environment variable --api-key-env, never from a flag.",
    )
    sample.add_argument("--out", type=Path, required=True, help="the samples file (JSONL)")
    sample.add_argument("--model", required=True, help="the model name the endpoint knows")
    sample.add_argument(
        "--base-url",
        default="https://api.openai.com/v1",
        help="the API root (default OpenAI; e.g. https://api.deepseek.com, "
        "http://localhost:8000/v1 for vLLM, http://localhost:11434/v1 for Ollama)",
    )
    sample.add_argument("-n", type=natural, default=20, help="answers per problem (20)")
    sample.add_argument("--temperature", type=float, default=1.0, help="temperature (1.0)")
    sample.add_argument("--max-tokens", type=natural, default=1024, help="per answer (1024)")
    sample.add_argument("--timeout", type=float, default=60.0, help="seconds per request (60)")
    sample.add_argument("--retries", type=natural, default=5, help="retries per request (5)")
    sample.add_argument("--concurrency", type=natural, default=4, help="requests in flight (4)")
    sample.add_argument(
        "--api-key-env",
        default="OPENAI_API_KEY",
        help="the environment variable holding the API key (OPENAI_API_KEY)",
    )
    sample.add_argument("--problems", nargs="+", metavar="ID", help="only these problems")
    sample.add_argument("--quiet", action="store_true", help="no progress bar")
    for p in (prompt, sample):
        p.add_argument(
            "--dataset",
            default="standard",
            help=f"a dataset file, or a shipped set: {SHIPPED}, or 'sygus' (the 100 SyGuS "
            "problems, prompted as Appendix A.2 does)",
        )
        p.add_argument(
            "--template", default="karel", help="'karel' (default), 'sygus' or a template file"
        )
        p.add_argument(
            "--max-states", type=natural, help="show at most N intermediate states per example"
        )
    prompt.set_defaults(func=_cmd_prior_prompt)
    sample.set_defaults(func=_cmd_prior_sample)
    build = sub.add_parser(
        "build",
        help="count the rules of a samples file per depth",
        description="Read every answer of a samples file, count rule uses per depth (answers "
        "that do not parse count the rules their words name), and print the parse rate and the "
        "rules favoured at each depth; --out writes the counts as JSON.",
    )
    build.add_argument("samples", type=Path, help="a samples file (JSONL)")
    build.add_argument(
        "--dataset",
        default="standard",
        help=f"a dataset file, or a shipped set: {SHIPPED}, or 'sygus'",
    )
    build.add_argument("--out", type=Path, help="write the counts here (JSON)")
    build.add_argument("--top", type=natural, default=3, help="rules shown per depth (3)")
    build.set_defaults(func=_cmd_prior_build)
