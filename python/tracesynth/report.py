"""Reports from ``tracesynth bench`` results: the thesis' tables as markdown, cactus plots as PNG.

A *run* is one configuration under one setting (its name plus any beam, RQ3 cap,
equivalence or prior it ran with, its budget, and its size and depth limits where they are not
the thesis' 12 nodes and depth 8). For every run the tables give the problems solved,
the solve rate and the mean steps (programs enumerated, an unsolved problem counted by all it
enumerated), overall and per depth, in the layout of the thesis' Tables 6.1-6.12, and the
mean held-out transfer of the programs found. A cactus plot shows, per run, how many problems
are solved within a number of enumerated programs (log x), like the thesis' Figures 6.1-6.8.
Plots need matplotlib (``pip install tracesynth[report]``).
"""

from __future__ import annotations

import json
from collections import defaultdict
from pathlib import Path

# The thesis' Karel tables: (figure, tables, title, configuration names).
THESIS_TABLES = [
    (
        "6.1",
        ("6.1", "6.2"),
        "Individual components",
        ["hysynth", "baseline", "probe", "probe+traces"],
    ),
    (
        "6.2",
        ("6.3", "6.4"),
        "Individual components with depth",
        [
            "hysynth+depth",
            "hysynth+depth+smoothing",
            "baseline",
            "probe+depth",
            "probe+traces+depth",
        ],
    ),
    (
        "6.5",
        ("6.7", "6.8"),
        "LLM and hybrid Probe variants",
        ["hysynth", "hysynth+probe", "hysynth+traces+probe", "baseline", "probe"],
    ),
    (
        "6.6",
        ("6.9", "6.10"),
        "Depth-aware hybrid configurations",
        [
            "hysynth+depth",
            "hysynth+probe+depth",
            "hysynth+traces+probe+depth",
            "hysynth+traces+probe+depth+smoothing",
            "baseline",
            "probe+depth",
            "probe+traces+depth",
        ],
    ),
]


def read_rows(path: str | Path) -> list[dict]:
    """The rows of a results file (a torn last line, from a killed run, is skipped)."""
    lines = Path(path).read_text().splitlines()
    rows = []
    for i, line in enumerate(lines):
        try:
            rows.append(json.loads(line))
        except json.JSONDecodeError:
            if i + 1 < len(lines):
                raise ValueError(f"{path}, line {i + 1}: not a result row") from None
    return rows


def prior_label(prior: dict) -> str:
    """A short name of the prior a row ran with; the stand-in says it is not an LLM."""
    if prior["kind"] == "stand-in":
        return f"stand-in prior (not an LLM) at rate {prior['rate']}, seed {prior['seed']}"
    models = f" ({', '.join(prior['models'])})" if prior["models"] else ""
    return f"LLM samples {prior['file']}{models}"


def run_label(row: dict) -> str:
    """The name of a row's run: its configuration and what it ran with beyond the name."""
    config = row["config"]
    parts = [config["name"]]
    if config.get("beam"):
        parts.append(f"beam {config['beam']['width']}")
    fit = (config.get("probe") or {}).get("fit")
    if isinstance(fit, dict) and fit.get("Trace", {}).get("max_states") is not None:
        parts.append(f"states {fit['Trace']['max_states']}")
    if config.get("equivalence") == "Observational":
        parts.append("equivalence")
    if row.get("prior"):
        parts.append(prior_label(row["prior"]))
    limits = row["limits"]
    parts.append(f"budget {limits['budget']}")
    if limits["max_size"] != 12:
        parts.append(f"size {limits['max_size']}")
    if limits["max_height"] != 9:
        parts.append(f"depth {limits['max_height'] - 1}")
    return ", ".join(parts)


def summarise(rows: list[dict]) -> dict[str, dict]:
    """Per run: problems, solved and mean steps overall and per depth, mean transfer."""
    runs: dict[str, list[dict]] = defaultdict(list)
    for row in rows:
        runs[run_label(row)].append(row)
    out = {}
    for label, mine in runs.items():
        depths = sorted({r["depth"] for r in mine})
        found = [r["transfer"] for r in mine if r["solved"] and r["transfer"] is not None]
        out[label] = {
            "name": mine[0]["config"]["name"],
            "problems": len(mine),
            "solved": sum(r["solved"] for r in mine),
            "mean_steps": sum(r["enumerated"] for r in mine) / len(mine),
            "transfer": sum(found) / len(found) if found else None,
            "by_depth": {
                d: {
                    "solved": sum(r["solved"] for r in mine if r["depth"] == d),
                    "mean_steps": _mean([r["enumerated"] for r in mine if r["depth"] == d]),
                }
                for d in depths
            },
            "steps_to_solve": sorted(r["enumerated"] for r in mine if r["solved"]),
        }
    return out


def _mean(values: list[float]) -> float:
    return sum(values) / len(values)


def _overall_table(runs: dict[str, dict], labels: list[str]) -> list[str]:
    lines = [
        "| Method | Solved | Solve rate (%) | Mean steps | Transfer |",
        "|---|---:|---:|---:|---:|",
    ]
    for label in labels:
        s = runs[label]
        transfer = "-" if s["transfer"] is None else f"{s['transfer']:.2f}"
        rate = 100 * s["solved"] / s["problems"]
        lines.append(
            f"| {label} | {s['solved']} | {rate:.2f} | {s['mean_steps']:.2f} | {transfer} |"
        )
    return lines


def _depth_table(runs: dict[str, dict], labels: list[str]) -> list[str]:
    depths = sorted({d for label in labels for d in runs[label]["by_depth"]})
    head = "| Method | " + " | ".join(f"Depth {d} solved | Depth {d} mean steps" for d in depths)
    lines = [head + " |", "|---|" + "---:|---:|" * len(depths)]
    for label in labels:
        cells = []
        for d in depths:
            by = runs[label]["by_depth"].get(d)
            cells += ["-", "-"] if by is None else [str(by["solved"]), f"{by['mean_steps']:.2f}"]
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    return lines


def markdown(rows: list[dict]) -> str:
    """The report: every run, then the thesis' tables for the runs they name."""
    runs = summarise(rows)
    labels = sorted(runs)
    out = ["# tracesynth bench report", "", f"{len(rows)} rows, {len(runs)} runs.", ""]
    out += ["## All runs", ""] + _overall_table(runs, labels) + [""]
    out += _depth_table(runs, labels) + [""]
    for figure, (overall, by_depth), title, names in THESIS_TABLES:
        present = [label for label in labels if runs[label]["name"] in names]
        missing = [n for n in names if not any(runs[label]["name"] == n for label in present)]
        out += [f"## {title} (the thesis' Tables {overall} and {by_depth}, Figure {figure})", ""]
        if present:
            out += [f"Table {overall}:", ""] + _overall_table(runs, present) + [""]
            out += [f"Table {by_depth}:", ""] + _depth_table(runs, present) + [""]
        if missing:
            out += ["Not run: " + ", ".join(missing) + ".", ""]
    states = [label for label in labels if runs[label]["name"] == "probe+traces+depth"]
    out += ["## Intermediate states (the thesis' Table 6.12, Figure 6.8)", ""]
    out += (_depth_table(runs, states) if states else ["Not run: probe+traces+depth."]) + [""]
    out += [
        "Tables 6.5, 6.6 and 6.11 are the thesis' SyGuS results; tracesynth has no SyGuS "
        "domain yet.",
        "",
    ]
    return "\n".join(out)


def cactus(rows: list[dict], path: str | Path, title: str = "Problems solved") -> None:
    """A cactus plot: problems solved within x programs enumerated (log x), one line per run."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        raise ValueError("plots need matplotlib: pip install 'tracesynth[report]'") from None
    runs = summarise(rows)
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for label in sorted(runs):
        steps = runs[label]["steps_to_solve"]
        ax.step([1, *steps], range(len(steps) + 1), where="post", label=label)
    ax.set_xscale("log")
    ax.set_xlabel("programs enumerated")
    ax.set_ylabel("problems solved")
    ax.set_title(title)
    ax.legend(fontsize="small")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def write_report(results: str | Path, out_dir: str | Path) -> list[Path]:
    """Writes ``report.md`` and one cactus plot per thesis figure with runs; returns the files."""
    rows = read_rows(results)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    written = [out / "report.md"]
    _write_atomically(written[0], markdown(rows))
    for figure, _, title, names in THESIS_TABLES:
        mine = [r for r in rows if r["config"]["name"] in names]
        if mine:
            path = out / f"cactus-{figure}.png"
            tmp = path.with_name(f".{path.name}.tmp.png")
            cactus(mine, tmp, title=f"{title} (Figure {figure})")
            tmp.replace(path)
            written.append(path)
    return written


def _write_atomically(path: Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(text)
    tmp.replace(path)
