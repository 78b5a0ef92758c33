#!/usr/bin/env bash
# The fuzz suite for SECONDS (default 600) twice over: every Rust target of tracesynth-fuzz
# for SECONDS in all (one worker at a time; findings in fuzz-findings/, the counts in
# fuzz-findings/summary.json), then the hypothesis suite over the Python entry points
# (tests/test_fuzz_api.py, its long profile) in passes with fresh seeds until SECONDS have
# passed. Expects the package installed (pip install ".[test]"). Exit non-zero on any finding.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-600}"

printf '\n==> Rust targets, %s s\n' "$seconds"
cargo run --release --locked --quiet -p tracesynth-fuzz -- \
    --time "$seconds" --out fuzz-findings --summary fuzz-findings/summary.json

printf '\n==> hypothesis suite, %s s\n' "$seconds"
end=$((SECONDS + seconds))
while ((SECONDS < end)); do
    TRACESYNTH_FUZZ_PROFILE=long TRACESYNTH_FUZZ_EXAMPLES=500 \
        python -m pytest -q -p no:cacheprovider "--hypothesis-seed=$RANDOM$RANDOM" tests/test_fuzz_api.py
done
