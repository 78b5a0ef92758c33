"""Reports from ``tracesynth bench`` results: the thesis' tables as markdown, cactus plots as PNG.

A *run* is one configuration under one setting (its name plus any beam, RQ3 cap,
equivalence or prior it ran with, its budget, and its size and depth limits where they are not
the thesis' 12 nodes and depth 8). For every run the tables give the problems solved,
the solve rate and the mean steps (programs enumerated, an unsolved problem counted by all it
enumerated), overall and per depth (the reference program's depth, counted as the thesis
counts it, so a set's depth-6 column lines up with the thesis' depth 6), in the layout of the
thesis' Tables 6.1-6.12, and the mean held-out transfer of the programs found. A cactus plot
shows, per run, how many problems are solved within a number of enumerated programs (log x),
like the thesis' Figures 6.1-6.8.
Plots need matplotlib (``pip install tracesynth[report]``).

A report reads one results file or several (:func:`tracesynth.merge.read_results`): a unit's
row seen twice counts once (a warning says how many were dropped), and rows of one unit that
disagree are an error, so a file that a unit reached twice never claims a problem twice.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Iterable
from pathlib import Path

from tracesynth.merge import read_results
from tracesynth.report_sygus import is_sygus, sygus_tables
from tracesynth.results import read_jsonl, replace_section, write_atomically
from tracesynth.runs import (
    mean,
    prior_label,
    read_rows,
    run_label,
    setting,
    summarise,
    tie_seed,
)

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


# The thesis' Karel numbers (Tables 6.1-6.4, 6.7-6.10), beam 10, budget 100,000, its own
# 150 problems and a DeepSeek prior: solved, mean steps, then (solved, mean steps) at depths
# 6, 7 and 8.
THESIS_RESULTS = {
    "hysynth": (116, 29806.30, ((47, 4327.26), (47, 13875.10), (22, 71216.54))),
    "baseline": (84, 19462.13, ((48, 2604.48), (27, 20903.74), (9, 34878.18))),
    "probe": (103, 16442.06, ((48, 3687.52), (43, 11353.74), (12, 34284.92))),
    "probe+traces": (100, 15582.72, ((48, 3076.56), (42, 12334.88), (10, 31336.72))),
    "hysynth+depth": (59, 22441.11, ((38, 8266.50), (13, 28241.28), (8, 30815.56))),
    "hysynth+depth+smoothing": (62, 14098.66, ((41, 4374.76), (19, 16247.44), (2, 21673.78))),
    "probe+depth": (94, 14075.76, ((47, 2797.12), (37, 12765.22), (10, 26664.94))),
    "probe+traces+depth": (117, 12704.61, ((48, 1824.86), (47, 7644.90), (22, 28644.06))),
    "hysynth+probe": (97, 40236.07, ((49, 3300.74), (38, 36954.00), (10, 80453.46))),
    "hysynth+traces+probe": (97, 38726.32, ((47, 5033.30), (38, 34134.44), (12, 77011.22))),
    "hysynth+probe+depth": (97, 36468.45, ((46, 10065.02), (38, 32883.12), (13, 66457.22))),
    "hysynth+traces+probe+depth": (
        126,
        22306.18,
        ((48, 3437.46), (49, 8482.24), (29, 54998.84)),
    ),
    "hysynth+traces+probe+depth+smoothing": (
        126,
        19235.86,
        ((48, 1724.24), (49, 5884.54), (29, 50098.80)),
    ),
}

# Table 6.12: probe+traces+depth under a cap on intermediate states (None: all of them).
THESIS_STATES = {
    0: ((48, 3077.62), (44, 8298.58), (16, 27177.40)),
    1: ((48, 3052.34), (47, 8191.36), (21, 33013.20)),
    2: ((48, 3047.94), (48, 7534.66), (22, 37220.72)),
    3: ((48, 3057.84), (48, 7373.96), (23, 35168.98)),
    5: ((48, 3059.78), (48, 7448.24), (24, 28884.44)),
    None: ((48, 3060.00), (47, 7757.86), (22, 28592.40)),
}


def _thesis_run(name: str, solved, mean_steps, by_depth) -> dict:
    """A thesis row in the shape of :func:`summarise`'s runs (the thesis has 50 problems per
    depth and reports no transfer)."""
    pairs = zip((6, 7, 8), by_depth, strict=True)
    depths = {d: {"solved": s, "mean_steps": m} for d, (s, m) in pairs}
    if solved is None:  # Table 6.12 gives depths only; 50 problems each, so means average
        solved = sum(s for s, _ in by_depth)
        mean_steps = sum(m for _, m in by_depth) / 3
    return {
        "name": name,
        "problems": 150,
        "solved": solved,
        "mean_steps": mean_steps,
        "transfer": None,
        "by_depth": depths,
    }


def _solved(count: float, spread: tuple | None = None) -> str:
    """A solved count: whole for one order, else the mean over seeds with its least-most."""
    if spread is None or spread[0] == spread[1]:
        return f"{count:g}" if count == int(count) else f"{count:.1f}"
    return f"{count:.1f} ({spread[0]}-{spread[1]})"


def _overall_table(runs: dict[str, dict], labels: list[str]) -> list[str]:
    lines = [
        "| Method | Solved | Solve rate (%) | Mean steps | Transfer |",
        "|---|---:|---:|---:|---:|",
    ]
    for label in labels:
        s = runs[label]
        transfer = "-" if s["transfer"] is None else f"{s['transfer']:.2f}"
        rate = 100 * s["solved"] / s["problems"]
        solved = _solved(s["solved"], s.get("solved_range"))
        lines.append(f"| {label} | {solved} | {rate:.2f} | {s['mean_steps']:.2f} | {transfer} |")
    return lines


def _depth_table(runs: dict[str, dict], labels: list[str]) -> list[str]:
    depths = sorted({d for label in labels for d in runs[label]["by_depth"]})
    head = "| Method | " + " | ".join(f"Depth {d} solved | Depth {d} mean steps" for d in depths)
    lines = [head + " |", "|---|" + "---:|---:|" * len(depths)]
    for label in labels:
        cells = []
        for d in depths:
            by = runs[label]["by_depth"].get(d)
            if by is None:
                cells += ["-", "-"]
            else:
                cells += [_solved(by["solved"], by.get("solved_range")), f"{by['mean_steps']:.2f}"]
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    return lines


def _cell(
    solved: float, mean_steps: float, transfer: float | None = None, spread: tuple | None = None
) -> str:
    cell = f"{_solved(solved, spread)} / {mean_steps:,.0f}"
    return cell if transfer is None else f"{cell} / {transfer:.2f}"


def side_by_side(rows: list[dict]) -> str:
    """The thesis' Karel tables with the thesis' numbers beside this run's prior-free rows, one
    column per setting (exact or beam, limits): cells are solved / mean steps (/ held-out
    transfer); under the beam with several tie seeds, the mean solved over the seeds with its
    least-most. HYSYNTH rows get a table of their own per prior, without the thesis' column:
    the thesis' came from DeepSeek answers, and the stand-in prior leaks the reference."""
    runs = summarise(rows)
    free = {k: r for k, r in runs.items() if r["prior"] is None and r["max_states"] is None}
    out = _thesis_tables(free, with_thesis=True, keep=lambda n: not n.startswith("hysynth"))
    for prior in sorted({r["prior"] for r in runs.values() if r["prior"]}):
        mine = {k: r for k, r in runs.items() if r["prior"] == prior and r["max_states"] is None}
        out += [f"### HYSYNTH rows on the {prior} (not comparable with the thesis' LLM rows)", ""]
        out += _thesis_tables(mine, with_thesis=False, keep=lambda n: n.startswith("hysynth"))
    out += [
        "Table 6.12 (probe+traces+depth, at most k intermediate states): solved / mean steps",
        "",
    ]
    out += ["| states | run | depth 6 | depth 7 | depth 8 |", "|---|---|---:|---:|---:|"]
    for cap, per_depth in THESIS_STATES.items():
        k = "all" if cap is None else str(cap)
        out.append(f"| {k} | thesis | " + " | ".join(_cell(*c) for c in per_depth) + " |")
        for label in sorted(runs):
            r = runs[label]
            if r["name"] == "probe+traces+depth" and r["max_states"] == cap:
                plain = r["setting"].replace(f", states {cap}", "")
                out.append(f"| {k} | {plain} | " + _depth_cells(r) + " |")
    return "\n".join(out + [""])


def _thesis_tables(mine: dict[str, dict], with_thesis: bool, keep) -> list[str]:
    """The thesis' overall and per-depth tables for the rows of `mine` whose names `keep`."""
    settings = sorted({r["setting"] for r in mine.values()})
    out: list[str] = []
    for _, (overall, by_depth), title, all_names in THESIS_TABLES:
        names = [n for n in all_names if keep(n)]
        if not names:
            continue
        head = ["thesis"] if with_thesis else []
        out += [f"Table {overall} ({title}): solved / mean steps (/ held-out transfer)", ""]
        out += ["| Method | " + " | ".join(head + settings) + " |"]
        out += ["|---|" + "---:|" * (len(settings) + len(head))]
        for name in names:
            solved, mean_steps, _ = THESIS_RESULTS[name]
            cells = [_cell(solved, mean_steps)] if with_thesis else []
            for setting_ in settings:
                r = _find(mine, name, setting_)
                cells.append("-" if r is None else _cell(*_overall(r)))
            out.append(f"| {name} | " + " | ".join(cells) + " |")
        out += ["", f"Table {by_depth}: solved / mean steps at depths 6, 7, 8", ""]
        out += ["| Method | run | depth 6 | depth 7 | depth 8 |", "|---|---|---:|---:|---:|"]
        for name in names:
            if with_thesis:
                per_depth = THESIS_RESULTS[name][2]
                out.append(
                    f"| {name} | thesis | " + " | ".join(_cell(*c) for c in per_depth) + " |"
                )
            for setting_ in settings:
                r = _find(mine, name, setting_)
                if r is not None:
                    out.append(f"| {name} | {setting_} | " + _depth_cells(r) + " |")
        out.append("")
    return out


def _find(runs: dict[str, dict], name: str, setting_: str) -> dict | None:
    return next((r for r in runs.values() if r["name"] == name and r["setting"] == setting_), None)


def _overall(r: dict) -> tuple:
    return r["solved"], r["mean_steps"], r["transfer"], r.get("solved_range")


def _depth_cells(r: dict) -> str:
    cells = []
    for d in (6, 7, 8):
        by = r["by_depth"].get(d)
        cells.append(
            "-" if by is None else _cell(by["solved"], by["mean_steps"], None, by["solved_range"])
        )
    return " | ".join(cells)


def markdown(rows: list[dict]) -> str:
    """The report: every run, then the thesis' tables for the runs they name."""
    runs = summarise(rows)
    labels = sorted(runs)
    out = ["# tracesynth bench report", "", f"{len(rows)} rows, {len(runs)} runs.", ""]
    out += ["## All runs", ""] + _overall_table(runs, labels) + [""]
    out += _depth_table(runs, labels) + [""]
    out += ["## Side by side with the thesis", "", side_by_side(rows)]
    for figure, (overall, by_depth), title, names in THESIS_TABLES:
        # Runs with a prior never stand beside the thesis' rows: its prior was DeepSeek's.
        present = [
            label
            for label in labels
            if runs[label]["name"] in names
            and runs[label]["max_states"] is None
            and runs[label]["prior"] is None
        ]
        missing = [n for n in names if not any(runs[label]["name"] == n for label in present)]
        side = dict(runs)
        order = []
        for name in names:
            side[f"thesis: {name}"] = _thesis_run(name, *THESIS_RESULTS[name])
            order += [f"thesis: {name}"] + [lb for lb in present if runs[lb]["name"] == name]
        out += [f"## {title} (the thesis' Tables {overall} and {by_depth}, Figure {figure})", ""]
        out += [f"Table {overall}:", ""] + _overall_table(side, order) + [""]
        out += [f"Table {by_depth}:", ""] + _depth_table(side, order) + [""]
        if missing:
            out += ["Not run here: " + ", ".join(missing) + ".", ""]
    out += ["## Intermediate states (the thesis' Table 6.12, Figure 6.8)", ""]
    side = dict(runs)
    order = []
    for cap, per_depth in THESIS_STATES.items():
        states = "all" if cap is None else str(cap)
        side[f"thesis: states {states}"] = _thesis_run("probe+traces+depth", None, None, per_depth)
        order.append(f"thesis: states {states}")
        order += [
            label
            for label in labels
            if runs[label]["name"] == "probe+traces+depth" and runs[label]["max_states"] == cap
        ]
    out += _depth_table(side, order) + [""]
    out += [
        "Thesis rows are the thesis' own numbers (its 150 problems, beam 10, budget 100,000, "
        "a DeepSeek prior). "
        "Tables 6.5, 6.6 and 6.11 are the thesis' SyGuS results: see the SyGuS section.",
        "",
    ]
    return "\n".join(out)


def report_text(rows: list[dict]) -> str:
    """The report of a results file: :func:`markdown` of its Karel and grid rows, then the
    SyGuS tables of its SyGuS rows (:mod:`tracesynth.report_sygus`)."""
    sygus = [r for r in rows if is_sygus(r)]
    if not sygus:
        return markdown(rows)
    others = [r for r in rows if not is_sygus(r)]
    text = markdown(others) if others else f"# tracesynth bench report\n\n{len(rows)} rows.\n"
    return f"{text}\n## SyGuS (the thesis' Tables 6.5, 6.6 and 6.11)\n\n{sygus_tables(sygus)}"


def cactus(rows: list[dict], path: str | Path, title: str, label=run_label) -> None:
    """A cactus plot: problems solved within x programs enumerated (log x), one line per
    ``label(row)``."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        raise ValueError("plots need matplotlib: pip install 'tracesynth[report]'") from None
    lines: dict[str, list[int]] = defaultdict(list)
    for row in rows:
        lines.setdefault(label(row), [])
        if row["solved"]:
            lines[label(row)].append(row["enumerated"])
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for name, steps in lines.items():
        steps.sort()
        ax.step([1, *steps], range(len(steps) + 1), where="post", label=name)
    ax.set_xscale("log")
    ax.set_xlabel("programs enumerated")
    ax.set_ylabel("problems solved")
    ax.set_title(title, fontsize="medium")
    ax.legend(fontsize="small", loc="upper left")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def _slug(text: str) -> str:
    return "".join(c if c.isalnum() else "-" for c in text).strip("-").replace("--", "-")


def _states(row: dict):
    fit = (row["config"].get("probe") or {}).get("fit")
    return fit["Trace"]["max_states"] if isinstance(fit, dict) and "Trace" in fit else None


def _plots(rows: list[dict]):
    """(file stem, title, rows, line label) per plot: each thesis figure once per setting and
    HYSYNTH prior, and Figure 6.8 (state caps) once per setting."""
    labels = sorted({prior_label(r["prior"]) for r in rows if r.get("prior")})
    priors: list[str | None] = [*labels] if labels else [None]
    plain = [r for r in rows if _states(r) is None]
    for prior in priors:
        mine = [r for r in plain if not r.get("prior") or prior_label(r["prior"]) == prior]
        suffix = "" if prior is None or len(priors) == 1 else f"-{_slug(prior)}"
        for figure, _, title, names in THESIS_TABLES:
            for where in sorted({setting(r) for r in mine}):
                chosen = [r for r in mine if r["config"]["name"] in names and setting(r) == where]
                if chosen:
                    name = f"cactus-{figure}-{_slug(where)}{suffix}"
                    what = f"{title} (Figure {figure}), {where}"
                    yield name, what, chosen, lambda r: r["config"]["name"]
    capped = [r for r in rows if r["config"]["name"] == "probe+traces+depth"]
    for where in sorted({setting(r).replace(f", states {_states(r)}", "") for r in capped}):
        chosen = [r for r in capped if setting(r).replace(f", states {_states(r)}", "") == where]
        if any(_states(r) is not None for r in chosen):
            yield (
                f"cactus-6.8-{_slug(where)}",
                f"Intermediate states, probe+traces+depth (Figure 6.8), {where}",
                chosen,
                lambda r: f"states {'all' if _states(r) is None else _states(r)}",
            )


def write_report(results: str | Path | Iterable[str | Path], out_dir: str | Path) -> list[Path]:
    """Writes ``report.md`` and the cactus plots (one per thesis figure and setting) of one
    results file or several; returns the files."""
    rows = read_results(results)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    written = [out / "report.md"]
    write_atomically(written[0], report_text(rows))
    for stem, title, chosen, label in _plots([r for r in rows if not is_sygus(r)]):
        path = out / f"{stem}.png"
        tmp = path.with_name(f".{path.name}.tmp.png")
        cactus(chosen, tmp, title=title, label=label)
        tmp.replace(path)
        written.append(path)
    return written


README_BEGIN = (
    "<!-- bench report: begin (tracesynth bench report RESULTS --page docs/results.md) -->"
)
README_END = "<!-- bench report: end -->"


# The sections the report fills on a page other than docs/results.md: each page's markers
# name the page, so that the command they show fills them in again.
SECTION_PAGES = {"grid-bench": "docs/robotball.md"}


def markers(section: str = "bench") -> tuple[str, str]:
    """The README's markers around a section the report fills: ``bench`` (the thesis'
    tables) or any other name (a search table, :func:`search_table`), on docs/results.md or
    the page :data:`SECTION_PAGES` names."""
    if section == "bench":
        return README_BEGIN, README_END
    page = SECTION_PAGES.get(section, "docs/results.md")
    command = f"tracesynth bench report RESULTS --page {page} --section {section}"
    return f"<!-- {section} report: begin ({command}) -->", f"<!-- {section} report: end -->"


def readme_section(rows: list[dict], section: str = "bench") -> str:
    """What ``--readme`` puts between the README's markers of ``section``: the side-by-side
    tables, the SyGuS tables (``sygus``), or a search table."""
    if section == "sygus":
        return sygus_tables(rows)
    return side_by_side(rows) if section == "bench" else search_table(rows)


def update_readme(
    results: str | Path | Iterable[str | Path], readme: str | Path, section: str = "bench"
) -> Path:
    """Replaces the text between the README's markers of ``section`` by
    :func:`readme_section` of the results (one file or several)."""
    begin, end = markers(section)
    return replace_section(readme, begin, end, readme_section(read_results(results), section))


def search_table(rows: list[dict]) -> str:
    """One results file's runs side by side: problems solved (and per depth), mean steps,
    mean and slowest seconds per problem, held-out transfer, and mean steps and mean seconds
    as ratios of the exact and the beam baseline's in the same file (same problems, limits and
    machine)."""
    runs = summarise(rows)
    seconds: dict[str, list[float]] = defaultdict(list)
    for row in rows:
        seconds[run_label(row)].append(row["seconds"])
    labels = sorted(runs)

    def baseline(beam: bool) -> str | None:
        return next(
            (
                lb
                for lb in labels
                if runs[lb]["name"] == "baseline"
                and runs[lb]["setting"].startswith("beam") == beam
                and runs[lb]["prior"] is None
            ),
            None,
        )

    bases = [
        (b, "exact" if b == baseline(False) else "beam") for b in (baseline(False), baseline(True))
    ]
    head = "| Method | Solved | Mean steps | Mean s | Slowest s | Transfer |"
    rule = "|---|---:|---:|---:|---:|---:|"
    for base, kind in bases:
        if base is not None:
            head += f" Steps / {kind} | Time / {kind} |"
            rule += "---:|---:|"
    depths = sorted({d for lb in labels for d in runs[lb]["by_depth"]})
    head += " " + " | ".join(f"d{d}" for d in depths) + " |"
    rule += "---:|" * len(depths)
    lines = [head, rule]
    mean_s = {lb: mean(seconds[lb]) for lb in labels}
    for lb in labels:
        s = runs[lb]
        transfer = "-" if s["transfer"] is None else f"{s['transfer']:.2f}"
        cells = [
            f"{_solved(s['solved'], s['solved_range'])} / {s['problems']}",
            f"{s['mean_steps']:,.0f}",
            f"{mean_s[lb]:.4f}",
            f"{max(seconds[lb]):.3f}",
            transfer,
        ]
        for base, _ in bases:
            if base is not None:
                cells.append(_ratio(s["mean_steps"], runs[base]["mean_steps"]))
                cells.append(_ratio(mean_s[lb], mean_s[base]))
        for d in depths:
            by = s["by_depth"].get(d)
            cells.append("-" if by is None else _solved(by["solved"], by.get("solved_range")))
        lines.append(f"| {lb} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def _ratio(value: float, base: float) -> str:
    return "-" if base == 0 else f"{value / base:.3g}"


# The results-file and run helpers live in tracesynth.results and tracesynth.runs; they stay
# importable from here, where the task suite and the prior's samples first found them.
__all__ = [
    "README_BEGIN",
    "README_END",
    "SECTION_PAGES",
    "THESIS_RESULTS",
    "THESIS_STATES",
    "THESIS_TABLES",
    "cactus",
    "markdown",
    "markers",
    "prior_label",
    "read_jsonl",
    "read_rows",
    "readme_section",
    "replace_section",
    "report_text",
    "run_label",
    "search_table",
    "setting",
    "side_by_side",
    "summarise",
    "tie_seed",
    "update_readme",
    "write_atomically",
    "write_report",
]
