"""tracesynth.bench and `tracesynth bench run`: rows, resuming, overrides."""

import json
import re

import pytest
import tracesynth
from results_file import tear
from tracesynth.cli import main


@pytest.fixture(scope="module")
def small():
    return tracesynth.Dataset.generate(depths=[6, 7], per_depth=2, seed=3)


def test_rows_record_what_ran_and_a_rerun_resumes(small, tmp_path):
    out = tmp_path / "results.jsonl"
    names = ["baseline", "probe+traces+depth"]
    rows = tracesynth.bench(small, names, out, budget=5_000, progress=False)
    assert len(rows) == 8 and len(out.read_text().splitlines()) == 8
    for row in rows:
        problem = small[row["problem"]]
        assert row["depth"] == problem.depth
        assert row["config"]["name"] in names and row["limits"]["budget"] == 5_000
        assert row["solved"] == (row["stop"] == "Solved") == (row["program"] is not None)
        if row["solved"]:
            program = tracesynth.karel.parse(row["program"])
            assert row["transfer"] == problem.transfer(program)
            assert tracesynth.synthesize(
                problem.problem(), config=row["config"], budget=5_000
            ).solved
    # Kill mid-write: a torn last line and lost rows are redone, nothing is duplicated.
    tear(out, keep=3, cut=20)
    again = tracesynth.bench(small, names, out, budget=5_000, progress=False)
    key = lambda r: (r["problem"], r["config"]["name"])  # noqa: E731
    assert sorted(map(key, again)) == sorted(map(key, rows))
    assert len(out.read_text().splitlines()) == 8


def test_overrides_reach_the_configuration(small, tmp_path):
    out = tmp_path / "r.jsonl"
    rows = tracesynth.bench(
        small,
        ["probe+traces+depth"],
        out,
        budget=2_000,
        beam=10,
        cycle=500,
        max_states=2,
        equivalence=True,
        progress=False,
    )
    config = rows[0]["config"]
    assert config["beam"]["width"] == 10 and config["equivalence"] == "Observational"
    assert config["probe"]["cycle"] == 500
    assert config["probe"]["fit"] == {"Trace": {"max_states": 2}}
    with pytest.raises(ValueError, match="cycle needs Probe"):
        tracesynth.bench(small, ["baseline"], out, cycle=10, progress=False)
    with pytest.raises(ValueError, match="needs prior rule counts"):
        tracesynth.bench(small, ["hysynth"], tmp_path / "h.jsonl", progress=False)


def test_command_line(small, tmp_path, capfd):
    data = tmp_path / "set.json"
    small.save(data)
    out = tmp_path / "r.jsonl"
    argv = ["bench", "run", "--dataset", str(data), "--out", str(out), "--budget", "3000"]
    assert main(argv + ["--configs", "baseline", "probe"]) == 0
    captured = capfd.readouterr()
    assert "8 rows in" in captured.out
    solved = sum(json.loads(line)["solved"] for line in out.read_text().splitlines())
    # The progress bar (tqdm's) ends at every row done, with the file's solved count.
    assert re.search(rf"bench: 100%.* 8/8 .*solved={solved}\]", captured.err), captured.err
    assert main(argv + ["--configs", "prior-free", "--quiet"]) == 0
    rows = [json.loads(line) for line in out.read_text().splitlines()]
    assert len(rows) == 4 * 5, "the prior-free rows, the first two reused"
    assert main(argv + ["--configs", "all"]) == 2
    assert "'all' includes the HYSYNTH rows" in capfd.readouterr().err
    assert main(["bench", "report", str(out), "--out", str(tmp_path / "rep")]) == 0
    assert "report.md" in capfd.readouterr().out
    assert "## All runs" in (tmp_path / "rep" / "report.md").read_text()


def test_report_tables_and_cactus_plots(small, tmp_path):
    from tracesynth.report import markdown, read_rows, write_report

    out = tmp_path / "r.jsonl"
    tracesynth.bench(small, ["baseline", "probe"], out, budget=20_000, progress=False)
    tracesynth.bench(small, ["baseline"], out, budget=20_000, beam=10, progress=False)
    rows = read_rows(out)
    text = markdown(rows)
    for label in (
        "baseline, budget 20000",
        "probe, budget 20000",
        "baseline, beam 10, budget 20000",
    ):
        mine = [r for r in rows if _label(r) == label]
        solved = sum(r["solved"] for r in mine)
        mean = sum(r["enumerated"] for r in mine) / len(mine)
        rate = 100 * solved / len(mine)
        assert f"| {label} | {solved} | {rate:.2f} | {mean:.2f} |" in text, label
        d6 = [r for r in mine if r["depth"] == 6]
        d6_mean = sum(r["enumerated"] for r in d6) / len(d6)
        assert f"| {label} | {sum(r['solved'] for r in d6)} | {d6_mean:.2f} |" in text
    assert "Table 6.1:" in text and "Not run here: hysynth, probe+traces." in text
    # Each thesis row (its numbers as the thesis prints them) comes before the runs of its
    # configuration here.
    part = text[text.index("## Individual components") :]
    table = part[part.index("Table 6.1:") : part.index("Table 6.2:")]
    thesis = "| thesis: baseline | 84 | 56.00 | 19462.13 | - |"
    assert thesis in table and "| thesis: probe+traces | 100 | 66.67 | 15582.72 | - |" in table
    assert table.index(thesis) < table.index("| baseline, budget 20000 |")
    assert table.index("| baseline, beam 10, budget 20000 |") < table.index("| thesis: probe |")

    # Side by side: the thesis' cell, then one per setting, each from the rows.
    def cell(label):
        mine = [r for r in rows if _label(r) == label]
        transfers = [r["transfer"] for r in mine if r["solved"] and r["transfer"] is not None]
        mean = sum(r["enumerated"] for r in mine) / len(mine)
        transfer = f" / {sum(transfers) / len(transfers):.2f}" if transfers else ""
        return f"{sum(r['solved'] for r in mine)} / {mean:,.0f}{transfer}"

    beam, exact = cell("baseline, beam 10, budget 20000"), cell("baseline, budget 20000")
    assert "| Method | thesis | beam 10, budget 20000 | exact, budget 20000 |" in text
    assert f"| baseline | 84 / 19,462 | {beam} | {exact} |" in text
    assert f"| probe | 103 / 16,442 | - | {cell('probe, budget 20000')} |" in text
    states = text[text.index("## Intermediate states") :]
    assert "| thesis: states 0 | 48 | 3077.62 | 44 | 8298.58 | 16 | 27177.40 |" in states
    assert "| thesis: states all | 48 | 3060.00 | 47 | 7757.86 | 22 | 28592.40 |" in states
    files = write_report(out, tmp_path / "report")
    names = sorted(p.name for p in files)
    assert names == [
        "cactus-6.1-beam-10-budget-20000.png",
        "cactus-6.1-exact-budget-20000.png",
        "cactus-6.2-beam-10-budget-20000.png",
        "cactus-6.2-exact-budget-20000.png",
        "cactus-6.5-beam-10-budget-20000.png",
        "cactus-6.5-exact-budget-20000.png",
        "cactus-6.6-beam-10-budget-20000.png",
        "cactus-6.6-exact-budget-20000.png",
        "report.md",
    ]
    for p in files:
        if p.suffix == ".png":
            assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert (tmp_path / "report" / "report.md").read_text() == text
    tracesynth.bench(small, ["probe+traces+depth"], out, budget=2_000, max_states=1, progress=False)
    text = markdown(read_rows(out))
    states = text.split("## Intermediate states")[1]
    capped = states.index("| probe+traces+depth, states 1, budget 2000 |")
    assert states.index("| thesis: states 1 |") < capped < states.index("| thesis: states 2 |")
    side = text.split("## Side by side")[1].split("Table 6.12")[1]
    assert side.index("| 1 | thesis |") < side.index("| 1 | exact, budget 2000 |")


def _label(row):
    beam = ", beam 10" if row["config"]["beam"] else ""
    return f"{row['config']['name']}{beam}, budget {row['limits']['budget']}"


def test_hysynth_rows_run_on_the_named_stand_in_prior(small, tmp_path, capfd):
    from tracesynth.report import markdown, read_rows

    out = tmp_path / "h.jsonl"
    with pytest.raises(ValueError, match="needs prior rule counts"):
        tracesynth.bench(small, ["hysynth"], out, budget=2_000, progress=False)
    rows = tracesynth.bench(
        small,
        ["hysynth+depth", "baseline"],
        out,
        budget=5_000,
        prior="stand-in",
        stand_in_rate=0.1,
        seed=4,
        progress=False,
    )
    stand_in = {"kind": "stand-in", "samples": 20, "rate": 0.1, "seed": 4}
    assert [r["prior"] for r in rows if r["config"]["name"] == "hysynth+depth"] == [stand_in] * 4
    assert {r["prior"] is None for r in rows if r["config"]["name"] == "baseline"} == {True}
    text = markdown(read_rows(out))
    assert "hysynth+depth, stand-in prior (not an LLM) at rate 0.1, seed 4" in text
    assert "LLM prior" not in text.replace("not an LLM", "")
    with pytest.raises(ValueError, match="prior must be"):
        tracesynth.bench(small, ["hysynth"], out, prior="gpt", progress=False)
    data = tmp_path / "set.json"
    small.save(data)
    argv = ["bench", "run", "--dataset", str(data), "--out", str(tmp_path / "all.jsonl")]
    assert main(argv + ["--configs", "all", "--prior", "stand-in", "--budget", "2000"]) == 0
    assert "52 rows in" in capfd.readouterr().out


def test_runs_under_other_limits_are_reported_apart(small, tmp_path):
    from tracesynth.report import markdown, read_rows

    out = tmp_path / "l.jsonl"
    tracesynth.bench(small, ["baseline"], out, budget=3_000, progress=False)
    tracesynth.bench(small, ["baseline"], out, budget=3_000, max_size=14, progress=False)
    tracesynth.bench(small, ["baseline"], out, budget=3_000, max_depth=6, progress=False)
    text = markdown(read_rows(out))
    assert "3 runs" in text
    assert "| baseline, budget 3000, size 14 |" in text
    assert "| baseline, budget 3000, depth 6 |" in text


def test_tie_seeds_give_one_run_with_its_spread_and_the_readme_section(small, tmp_path, capfd):
    import gzip

    from tracesynth.report import README_BEGIN, README_END, read_rows, summarise

    out, data = tmp_path / "results.jsonl", tmp_path / "small.json"
    small.save(data)
    args = ["bench", "run", "--dataset", str(data), "--out", str(out), "--configs", "baseline"]
    args += ["--budget", "3000"]
    assert main([*args, "--beam", "10", "--tie-seeds", "0", "1", "2", "--quiet"]) == 0
    assert main([*args, "--tie-seeds", "1", "--quiet"]) != 0
    assert "give --beam WIDTH too" in capfd.readouterr().err
    rows = read_rows(out)
    assert sorted({r["config"]["beam"]["tie_seed"] for r in rows}) == [0, 1, 2]
    (run,) = summarise(rows).values()
    seed = lambda r: r["config"]["beam"]["tie_seed"]  # noqa: E731
    solved = [sum(r["solved"] for r in rows if seed(r) == s) for s in (0, 1, 2)]
    assert run["problems"] == len(small) and run["seeds"] == 3
    assert run["solved"] == pytest.approx(sum(solved) / 3)
    assert run["solved_range"] == (min(solved), max(solved))
    # The results read the same gzipped, and --readme rewrites only the marked section.
    packed = tmp_path / "results.jsonl.gz"
    packed.write_bytes(gzip.compress(out.read_bytes()))
    assert read_rows(packed) == rows
    readme = tmp_path / "README.md"
    readme.write_text(f"# Title\n\nbefore\n{README_BEGIN}\nold tables\n{README_END}\nafter\n")
    assert main(["bench", "report", str(packed), "--readme", str(readme)]) == 0
    text = readme.read_text()
    assert text.startswith("# Title\n\nbefore\n") and text.endswith(f"{README_END}\nafter\n")
    assert "old tables" not in text and "| baseline | 84 / 19,462 |" in text
    readme.write_text("no markers")
    assert main(["bench", "report", str(packed), "--readme", str(readme)]) != 0
    assert "section to replace" in capfd.readouterr().err
