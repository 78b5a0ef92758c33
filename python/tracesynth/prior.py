"""HYSYNTH priors from real LLMs (thesis §5.1): prompts, an OpenAI-compatible client, a
samples cache, and rule counts per depth.

The pipeline is three steps, each usable on its own:

1. :func:`karel_prompt` fills the thesis' prompt template (Appendix A.1) from a benchmark
   problem: the grammar as a CFG block, the examples as ASCII worlds with their intermediate
   states. Templates are plain files; pass your own path to change the wording.
2. :func:`sample` asks an OpenAI-compatible chat-completions endpoint (OpenAI, DeepSeek, vLLM,
   Ollama, a llama.cpp server...) for ``n`` answers per problem and appends them to a samples
   file: JSONL, one line per problem with ``problem``, ``completions``, the model, its
   parameters and the prompt's hash. The file is the cache: a problem whose (prompt hash,
   model, parameters) key is in it is not asked again, so a rerun costs nothing, an
   interrupted run resumes, and the file can be shared and committed.
3. :func:`build` reads every answer (code fences, prose, wrong case, trailing explanations:
   see :func:`tracesynth.read_answer`), counts rule uses per depth and reports the parse rate
   per problem. ``tracesynth bench run --prior-samples FILE`` runs the HYSYNTH rows on them;
   ``synthesize(problem, config="hysynth+depth", prior=counts)`` runs one problem.

The API key is read only from the environment variable ``LLMConfig.api_key_env`` (default
``OPENAI_API_KEY``); it is never printed, logged or written: every message relayed from an
endpoint (error bodies, exception texts) and every answer written has the key, and any
``Bearer`` credential, replaced by :data:`REDACTED` (see :func:`redact`).
"""

from __future__ import annotations

import hashlib
import json
import os
import re
import sys
import threading
import time
from collections.abc import Callable, Iterable
from concurrent.futures import ThreadPoolExecutor, as_completed
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

from tqdm.auto import tqdm

from tracesynth._core import PriorCounts, grammar_cfg, prior_counts
from tracesynth.results import write_atomically

TEMPLATES = ("karel", "sygus")
"""The shipped prompt templates (Appendix A of the thesis): ``karel`` (with traces) and
``sygus``."""

_PLACEHOLDERS = ("{GRAMMAR_BLOCK}", "{EXAMPLES_BLOCK}")


REDACTED = "[redacted]"
"""What :func:`redact` puts in place of an API key or a ``Bearer`` credential."""

# A credential as an Authorization header carries it: "Bearer" and the token after it.
_BEARER = re.compile(r"(?i)\bbearer\s+[^\s\"',;]+")


class LLMError(RuntimeError):
    """An LLM endpoint failed (after retries), or a samples file cannot be used."""


def redact(text: str, key: str | None) -> str:
    """``text`` with every occurrence of the API key ``key`` and every ``Bearer <token>``
    (an Authorization header's value) replaced by :data:`REDACTED`: what a server may echo
    into an error body or an answer, before we print, raise or write it."""
    if key:
        text = text.replace(key, REDACTED)
    return _BEARER.sub(f"Bearer {REDACTED}", text)


def load_template(template: str | os.PathLike = "karel") -> str:
    """A shipped template by name (see :data:`TEMPLATES`), or the text of a template file.

    A template holds ``{GRAMMAR_BLOCK}`` and ``{EXAMPLES_BLOCK}``, which the prompt functions
    replace."""
    if isinstance(template, str) and template in TEMPLATES:
        return resources.files("tracesynth").joinpath(f"prompts/{template}.txt").read_text()
    text = Path(template).read_text()
    missing = [p for p in _PLACEHOLDERS if p not in text]
    if missing:
        raise ValueError(f"template {template} lacks the placeholder(s) {', '.join(missing)}")
    return text


def fill(template: str, grammar_block: str, examples_block: str) -> str:
    """A template's text with its two placeholders replaced."""
    return template.replace("{GRAMMAR_BLOCK}", grammar_block).replace(
        "{EXAMPLES_BLOCK}", examples_block
    )


def examples_block(problem, max_states: int | None = None) -> str:
    """The examples of a :class:`tracesynth.BenchmarkProblem` as the prompt shows them: per
    example the input world, its intermediate states (the first ``max_states`` of them when
    given, saying how many are left out) and the output world, in the ASCII format."""
    if max_states is not None and max_states < 0:
        raise ValueError(f"max_states must be at least 0, got {max_states}")
    parts = []
    for i, (start, trace, end) in enumerate(problem.examples, 1):
        middle = trace[1:-1]
        shown = middle if max_states is None else middle[:max_states]
        lines = [f"## Example {i}", "Input:", start.to_ascii().rstrip()]
        for k, state in enumerate(shown, 1):
            lines += [f"Intermediate state {k}:", state.to_ascii().rstrip()]
        if len(shown) < len(middle):
            lines.append(f"({len(middle) - len(shown)} more intermediate states not shown)")
        lines += ["Output:", end.to_ascii().rstrip()]
        parts.append("\n".join(lines))
    return "\n\n".join(parts)


def karel_prompt(problem, template: str | os.PathLike = "karel", max_states=None) -> str:
    """The thesis' Karel prompt (Appendix A.1) for a benchmark problem: its grammar's CFG and
    its examples with their traces (at most ``max_states`` intermediate states each)."""
    return fill(
        load_template(template),
        grammar_cfg(problem.grammar),
        examples_block(problem, max_states),
    )


def sygus_prompt(grammar_block: str, examples: str, template="sygus") -> str:
    """The thesis' SyGuS prompt (Appendix A.2) from a SyGuS grammar and its examples, as text;
    :func:`tracesynth.sygus.prompt` fills it from a :class:`~tracesynth.SygusProblem`."""
    return fill(load_template(template), grammar_block, examples)


@dataclass(frozen=True)
class LLMConfig:
    """Where and how to ask: an OpenAI-compatible endpoint and the sampling parameters.

    ``base_url`` is the API root (``https://api.deepseek.com``, ``http://localhost:8000/v1``
    for vLLM, ``http://localhost:11434/v1`` for Ollama). ``n`` answers per problem are asked
    for; servers that return fewer choices per request are asked again for the rest.
    ``timeout`` (seconds) bounds each request; ``retries`` is how often a request is retried
    on 429, 5xx, timeouts, dropped connections and malformed responses, with exponential
    backoff (a ``Retry-After`` header is honoured); ``concurrency`` caps requests in flight.
    """

    model: str
    base_url: str = "https://api.openai.com/v1"
    n: int = 20
    temperature: float = 1.0
    max_tokens: int = 1024
    timeout: float = 60.0
    retries: int = 5
    concurrency: int = 4
    api_key_env: str = "OPENAI_API_KEY"

    def __post_init__(self):
        if self.n < 1 or self.concurrency < 1 or self.retries < 0 or self.max_tokens < 1:
            raise ValueError("n, concurrency and max_tokens must be at least 1, retries >= 0")
        if self.timeout <= 0:
            raise ValueError(f"timeout must be positive, got {self.timeout}")

    def params(self) -> dict:
        """The parameters that change the answers, recorded with them and part of the key."""
        return {"n": self.n, "temperature": self.temperature, "max_tokens": self.max_tokens}


def cache_key(prompt: str, config: LLMConfig) -> str:
    """The samples file's key for a prompt: SHA-256 of (prompt hash, model, parameters)."""
    key = {"prompt_sha256": _sha256(prompt), "model": config.model, **config.params()}
    return _sha256(json.dumps(key, sort_keys=True))


def valid_unicode(text: str) -> str:
    """``text`` with every lone surrogate (which a JSON answer can carry as ``\\ud800``, but no
    reader of our files accepts) replaced by U+FFFD, so that a samples file we write can be
    read back."""
    return text.encode("utf-8", "surrogatepass").decode("utf-8", "replace")


def _sha256(text: str) -> str:
    return hashlib.sha256(text.encode()).hexdigest()


def _client(config: LLMConfig):
    try:
        import openai
    except ImportError as e:
        raise LLMError(
            "the LLM client needs the openai package: pip install 'tracesynth[llm]'"
        ) from e
    key = os.environ.get(config.api_key_env)
    if not key:
        print(
            f"tracesynth: {config.api_key_env} is not set; sending the placeholder key EMPTY "
            "(local servers accept it)",
            file=sys.stderr,
        )
    return openai.OpenAI(
        base_url=config.base_url,
        api_key=key or "EMPTY",
        timeout=config.timeout,
        max_retries=config.retries,
    )


def complete(prompt: str, config: LLMConfig, client=None) -> list[str]:
    """``config.n`` answers to one prompt, as text. Raises :class:`LLMError` with the cause
    once the retries are spent. The client's API key is redacted (:func:`redact`) from the
    answers and from every error message."""
    client = client or _client(config)
    import openai  # present: _client checked

    key = getattr(client, "api_key", None)
    answers: list[str] = []
    error: Exception | None = None
    malformed = 0
    while len(answers) < config.n:
        try:
            response = client.chat.completions.create(
                model=config.model,
                messages=[{"role": "user", "content": prompt}],
                n=config.n - len(answers),
                temperature=config.temperature,
                max_tokens=config.max_tokens,
            )
            got = [c.message.content for c in response.choices if c.message.content is not None]
        except (ValueError, TypeError, AttributeError, openai.APIResponseValidationError) as e:
            got, error = [], e
        except openai.APIError as e:
            # Not chained: the cause's text is the server's, key included.
            raise LLMError(redact(_failure(e, config), key)) from None
        else:
            error = None
        if not got:
            malformed += 1
            if malformed > config.retries:
                why = f": {error}" if error else " (no choices)"
                raise LLMError(redact(f"{config.base_url} sent malformed responses{why}", key))
            time.sleep(min(0.5 * 2 ** (malformed - 1), 8.0))
            continue
        answers.extend(redact(a, key) for a in got)
    return answers[: config.n]


def _failure(error, config: LLMConfig) -> str:
    """Why a request failed, once the client's retries are spent, as the server said it."""
    import openai

    if isinstance(error, openai.APIStatusError):
        hint = f" (is {config.api_key_env} set?)" if error.status_code in (401, 403) else ""
        return f"{config.base_url} answered {error.status_code}{hint}: {error.message}"
    if isinstance(error, openai.APITimeoutError):
        return (
            f"{config.base_url} sent no answer within {config.timeout} s ({config.retries} retries)"
        )
    if isinstance(error, openai.APIConnectionError):
        return f"cannot reach {config.base_url} ({config.retries} retries): {error}"
    return f"{config.base_url} failed: {error}"


@dataclass
class SampleRun:
    """What :func:`sample` did: problems asked now, found in the file, and the file."""

    out: Path
    asked: int = 0
    cached: int = 0
    failed: dict[str, str] = field(default_factory=dict)


def read_samples(path: str | os.PathLike) -> list[dict]:
    """The lines of a samples file; a torn last line (a run killed mid-write) is dropped,
    any other bad line is an error naming it."""
    path = Path(path)
    if not path.exists():
        return []
    lines = path.read_text().splitlines()
    rows = []
    for i, line in enumerate(lines, 1):
        if not line.strip():
            continue
        try:
            row = json.loads(line)
        except json.JSONDecodeError as e:
            if i == len(lines):
                break
            raise LLMError(f"{path}, line {i}: not JSON: {e}") from e
        if not isinstance(row, dict) or "problem" not in row or "completions" not in row:
            raise LLMError(f"{path}, line {i}: a sample line needs 'problem' and 'completions'")
        rows.append(row)
    return rows


def sample(
    problems: Iterable,
    out: str | os.PathLike,
    config: LLMConfig,
    *,
    template: str | os.PathLike = "karel",
    max_states: int | None = None,
    progress: bool = True,
    prompt: Callable[[Any], str] | None = None,
) -> SampleRun:
    """Asks the LLM for ``config.n`` answers to each problem's prompt and appends them to the
    samples file ``out``, skipping problems whose key the file already holds. A problem's
    prompt is ``prompt(problem)`` when given (``tracesynth.sygus.prompt`` for SyGuS problems,
    Appendix A.2), else :func:`karel_prompt` with ``template`` and ``max_states``. Requests run
    ``config.concurrency`` at a time; each line is written and flushed as it arrives, so a
    killed run loses only the requests in flight. Problems that fail are reported together at
    the end (:class:`LLMError`) after the others are written; a rerun asks only for those."""
    out = Path(out)
    existing = read_samples(out)
    text = "".join(json.dumps(row) + "\n" for row in existing)
    if out.exists() and out.read_text() != text:
        write_atomically(out, text)  # drop a torn last line before appending
    held = {row["problem"]: row for row in existing}
    run = SampleRun(out)
    todo = []
    for problem in problems:
        text = prompt(problem) if prompt else karel_prompt(problem, template, max_states)
        key = cache_key(text, config)
        row = held.get(problem.id)
        if row is None:
            todo.append((problem.id, text, key))
        elif row.get("key") == key:
            run.cached += 1
        else:
            raise LLMError(
                f"{out} holds answers for {problem.id} from another prompt, model or "
                f"parameters ({row.get('model')}, {row.get('params')}); a file keeps one set "
                "of answers per problem, so write these to another file"
            )
    if not todo:
        return run
    client = _client(config)
    lock = threading.Lock()
    bar = tqdm(
        total=len(todo), desc="prior sample", unit="problem", disable=not progress, file=sys.stderr
    )
    with bar, out.open("a") as file, ThreadPoolExecutor(config.concurrency) as pool:
        jobs = {
            pool.submit(complete, text, config, client): (pid, text, key) for pid, text, key in todo
        }
        for job in as_completed(jobs):
            pid, text, key = jobs[job]
            try:
                answers = job.result()
            except LLMError as e:
                run.failed[pid] = str(e)
            else:
                line = {
                    "problem": pid,
                    "model": config.model,
                    "params": config.params(),
                    "prompt_sha256": _sha256(text),
                    "key": key,
                    "completions": [valid_unicode(a) for a in answers],
                }
                with lock:
                    file.write(json.dumps(line) + "\n")
                    file.flush()
                run.asked += 1
            bar.set_postfix(cached=run.cached, failed=len(run.failed), refresh=False)
            bar.update()
    if run.failed:
        first = "; ".join(f"{p}: {e}" for p, e in list(run.failed.items())[:3])
        raise LLMError(
            f"{len(run.failed)} of {len(todo)} problems failed (a rerun asks only for them). "
            f"{first}"
        )
    return run


def build(samples: str | os.PathLike, dataset) -> dict[str, PriorCounts]:
    """Rule counts per depth for every problem of ``dataset`` that the samples file has
    answers for, keyed by problem id: the counts ``bench(prior_samples=...)`` uses."""
    return dict(prior_counts(dataset, Path(samples)))


def summary(counts: dict[str, PriorCounts], top: int = 3) -> str:
    """The parse rates (over all problems, and answers parsed per problem), and per node depth
    the rules the answers use most (their share of the depth's uses, over all problems). Node
    depths count as the thesis counts depth: the root is at depth 1, so ``depth 1`` is the
    counts' first row."""
    if not counts:
        return "no problems"
    rates = sorted(c.parse_rate for c in counts.values())
    low = sum(r < 0.5 for r in rates)
    lines = [
        f"parse rate: mean {sum(rates) / len(rates):.2f} over {len(rates)} problems "
        f"(min {rates[0]:.2f}; {low} below 0.50)"
    ]
    per_problem = [f"{pid} {c.parsed}/{c.answers}" for pid, c in counts.items()]
    lines.append("parsed per problem:")
    lines += ["  " + ", ".join(per_problem[i : i + 6]) for i in range(0, len(per_problem), 6)]
    for d, total in enumerate(_uses_per_depth(counts)):
        uses = sum(total.values())
        if uses == 0:
            continue
        best = sorted(total, key=lambda name: -total[name])[:top]
        favoured = ", ".join(f"{n} {total[n] / uses:.2f}" for n in best if total[n] > 0)
        lines.append(f"depth {d + 1}: {favoured}")
    return "\n".join(lines)


def _uses_per_depth(counts: dict[str, PriorCounts]) -> list[dict[str, float]]:
    """Per depth row, each rule's uses summed over all problems, by rule name (a SyGuS
    problem's grammar is its own, so rules line up by name, not by position). Each problem's
    rows are read once: ``PriorCounts.rows`` converts all of them from Rust, so reading it
    per depth made this quadratic in the depth of the answers."""
    totals: list[dict[str, float]] = []
    for c in counts.values():
        rows, names = c.rows, c.rules
        totals += [{} for _ in range(len(rows) - len(totals))]
        for total, row in zip(totals, rows, strict=False):
            for name, uses in zip(names, row, strict=True):
                total[name] = total.get(name, 0.0) + uses
    return totals


def save(counts: dict[str, PriorCounts], path: str | os.PathLike, samples: str = "") -> None:
    """Writes counts as JSON (atomically): per problem its rows (row ``d`` counts the nodes at
    depth ``d + 1``, the root's row first), answers, parsed answers and parse rate, and its
    grammar and rule names where they differ from the file's (each SyGuS problem has its own
    grammar). :func:`load` reads them back."""
    first = next(iter(counts.values()), None)
    data = {
        "format": "tracesynth-prior-counts",
        "version": 1,
        "samples": str(samples),
        "grammar": first.grammar if first else None,
        "rules": first.rules if first else [],
        # Depth as the thesis counts it: the first row holds the root's uses.
        "first_row_depth": 1,
        "problems": {pid: _entry(c, first) for pid, c in counts.items()},
    }
    write_atomically(Path(path), json.dumps(data, indent=1) + "\n")


def _entry(c: PriorCounts, first: PriorCounts | None) -> dict:
    """A problem's entry in a counts file: its grammar and rules only where not the file's."""
    entry = {"answers": c.answers, "parsed": c.parsed, "parse_rate": c.parse_rate, "rows": c.rows}
    if first is not None and (c.grammar, c.rules) != (first.grammar, first.rules):
        entry |= {"grammar": c.grammar, "rules": c.rules}
    return entry


def load(path: str | os.PathLike) -> dict[str, PriorCounts]:
    """Counts written by :func:`save` (or ``tracesynth prior build --out``), by problem id."""
    data = json.loads(Path(path).read_text())
    if data.get("format") != "tracesynth-prior-counts":
        raise ValueError(f"{path} is not a prior-counts file (tracesynth prior build --out)")
    return {
        pid: PriorCounts._from_parts(
            e["rows"],
            e.get("grammar", data["grammar"]),
            e.get("rules", data["rules"]),
            e.get("answers", 0),
            e.get("parsed", 0),
        )
        for pid, e in data["problems"].items()
    }
