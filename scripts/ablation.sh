#!/usr/bin/env bash
# The README's results: the thesis' whole Karel ablation on the standard set, at its budget
# (100,000) with its beam (10) and with exact enumeration, RQ3's state caps, the HYSYNTH rows
# on the stand-in prior (not an LLM), all 13 again with room for 14-node programs (past the
# thesis' 12, which every reference fits), and synthesize's default (probe+traces+depth+keep);
# then the report. Resumable: a rerun skips finished rows. Usage: bash scripts/ablation.sh [DIR]
set -euo pipefail
out=${1:-ablation}
mkdir -p "$out"
rows="$out/results.jsonl"
start=$SECONDS
run() { tracesynth bench run --out "$rows" --budget 100000 "$@"; }
run --configs all --prior stand-in --beam 10
run --configs all --prior stand-in
for k in 0 1 2 3 5; do
    run --configs probe+traces+depth --beam 10 --max-states "$k"
    run --configs probe+traces+depth --max-states "$k"
done
run --configs all --prior stand-in --max-size 14
for extra in "" "--beam 10" "--max-size 14"; do
    run --configs probe+traces+depth+keep $extra   # the default of synthesize, not a thesis row
done
echo "ablation: $((SECONDS - start)) s"
tracesynth bench report "$rows" --out "$out"
