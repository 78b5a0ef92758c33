"""The fuzz campaign block of a results page, from the summary ``tracesynth-fuzz --summary``
wrote (``--page FILE``; ``--readme`` is its earlier name).

python scripts/fuzz_report.py results/fuzz-campaign.json                  # print the block
python scripts/fuzz_report.py results/fuzz-campaign.json --page docs/results.md  # fill it in
"""

import argparse
import json
import sys
from pathlib import Path

COMMAND = "python scripts/fuzz_report.py results/fuzz-campaign-*.json --page docs/results.md"
BEGIN = f"<!-- fuzz report: begin ({COMMAND}) -->"
END = "<!-- fuzz report: end -->"
MIB = 1 << 20


def campaign_command(summary: dict) -> str:
    """The command line that ran the campaign."""
    words = ["tracesynth-fuzz"]
    if summary["time_seconds"] is not None:
        words += ["--time", f"{summary['time_seconds']:g}"]
    if summary["inputs_per_target"] is not None:
        words += ["--inputs", str(summary["inputs_per_target"])]
    words += ["--jobs", str(summary["jobs"]), "--seed", str(summary["seed"])]
    return " ".join(words)


def combined(summaries: list[dict]) -> dict:
    """The runs' counts added up per target (in the first run's order) and over all; the
    bounds, the same in every run, from the first."""
    targets = {}
    for summary in summaries:
        for t in summary["targets"]:
            into = targets.setdefault(
                t["target"], {"target": t["target"], "inputs": 0, "findings": 0, "peak_bytes": 0}
            )
            into["inputs"] += t["inputs"]
            into["findings"] += t["findings"]
            into["peak_bytes"] = max(into["peak_bytes"], t["peak_bytes"])
    bounds = (
        "allocation_bound_bytes",
        "stack_bytes",
        "input_time_limit_seconds",
        "max_message_chars",
        "run_events",
    )
    if any(s[b] != summaries[0][b] for s in summaries for b in bounds):
        raise ValueError("the runs of one campaign must share their bounds")
    return {
        **{b: summaries[0][b] for b in bounds},
        "commands": [campaign_command(s) for s in summaries],
        "inputs": sum(s["inputs"] for s in summaries),
        "findings": sum(s["findings"] for s in summaries),
        "targets": list(targets.values()),
    }


def block(summaries: list[dict]) -> str:
    """The block: one row per target, a total, and the bounds the inputs were held to."""
    c = combined(summaries)
    rows = ["| target | inputs | findings | peak allocation of one input |", "|---|---:|---:|---:|"]
    for t in c["targets"]:
        peak = t["peak_bytes"] / MIB
        rows.append(f"| `{t['target']}` | {t['inputs']:,} | {t['findings']} | {peak:.1f} MiB |")
    peak = max(t["peak_bytes"] for t in c["targets"]) / MIB
    rows.append(f"| all | {c['inputs']:,} | {c['findings']} | {peak:.1f} MiB |")
    runs = " and ".join(f"`{command}`" for command in c["commands"])
    ran = f"{runs} read {c['inputs']:,} inputs"
    if c["findings"]:
        return "\n".join(rows) + f"\n\n{ran} and found {c['findings']} failures.\n"
    bound, stack = c["allocation_bound_bytes"] // MIB, c["stack_bytes"] // MIB
    text = (
        f"{ran} and found no panic, crash, abort, hang or broken invariant, and no input "
        f"allocated more than {peak:.1f} MiB at once. The bounds: {bound} MiB of allocation "
        f"per input, a {stack} MiB stack, {c['input_time_limit_seconds']:g} s per input, "
        f"error messages of at most {c['max_message_chars']:,} characters, runs of at most "
        f"{c['run_events']:,} events."
    )
    return "\n".join(rows) + "\n\n" + text + "\n"


def update(page: Path, summaries: list[dict]) -> None:
    """Replaces the page's block between the markers."""
    text = page.read_text()
    head, rest = text.split(BEGIN, 1)
    _, tail = rest.split(END, 1)
    page.write_text(f"{head}{BEGIN}\n{block(summaries)}{END}{tail}")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("summaries", type=Path, nargs="+")
    parser.add_argument(
        "--page",
        "--readme",
        dest="page",
        type=Path,
        metavar="FILE",
        help="fill the block between FILE's fuzz-report markers (--readme: the earlier name)",
    )
    args = parser.parse_args(argv)
    summaries = [json.loads(path.read_text()) for path in args.summaries]
    if args.page:
        update(args.page, summaries)
    else:
        sys.stdout.write(block(summaries))
    return 0


if __name__ == "__main__":
    sys.exit(main())
