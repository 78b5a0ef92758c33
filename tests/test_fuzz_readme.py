"""The reliability page: the results page's campaign block is the report of the committed
summary, and the reliability page's short fuzz run runs."""

import json
import re
import shlex
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SECTION = (ROOT / "docs" / "reliability.md").read_text()
RESULTS = (ROOT / "docs" / "results.md").read_text()

sys.path.insert(0, str(ROOT / "scripts"))
import fuzz_report  # noqa: E402


def test_the_campaign_block_is_the_report_of_the_committed_summaries():
    block = RESULTS.split(fuzz_report.BEGIN, 1)[1].split(fuzz_report.END, 1)[0]
    paths = sorted((ROOT / "results").glob("fuzz-campaign-*.json"))
    summaries = [json.loads(p.read_text()) for p in paths]
    assert block.strip() == fuzz_report.block(summaries).strip()
    # The campaign: at least 10M inputs in all. Every run covered all twelve targets,
    # found nothing, and its counts add up.
    assert sum(s["inputs"] for s in summaries) >= 10_000_000
    for summary in summaries:
        assert len(summary["targets"]) == 12 and summary["findings"] == 0
        assert sum(t["inputs"] for t in summary["targets"]) == summary["inputs"]


def test_the_short_fuzz_run_of_the_readme_runs(tmp_path):
    [command] = re.findall(r"```sh\n(cargo run .*tracesynth-fuzz.*)\n```", SECTION)
    words = shlex.split(command.replace("fuzz-findings", str(tmp_path / "findings")))
    done = subprocess.run(
        words, cwd=ROOT, capture_output=True, text=True, timeout=1200, check=False
    )
    assert done.returncode == 0, done.stderr[-2000:]
    for target in ("karel-thesis", "grid-program"):
        assert re.search(rf"^{target}: 2000 inputs .*, 0 findings", done.stdout, flags=re.M), (
            done.stdout
        )
