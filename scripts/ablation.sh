#!/usr/bin/env bash
# The results page's tables: the thesis' Karel ablation on the thesis' own problems (--dataset
# thesis), at its budget of 100,000 programs. Its prior-free rows and RQ3's state caps under
# its beam of width 10, once per tie order (5 seeds), and with exact enumeration beside them;
# then the HYSYNTH rows on the stand-in prior (not an LLM), which the report keeps apart from
# the thesis' DeepSeek figures; then the report and, on the thesis' problems, the committed
# results/thesis-ablation.jsonl.gz and the results page's tables from it. Resumable: a rerun skips
# finished rows. Usage: bash scripts/ablation.sh [DIR] [DATASET]
set -euo pipefail
out=${1:-ablation}
dataset=${2:-thesis}
mkdir -p "$out"
rows="$out/results.jsonl"
seeds=(0 1 2 3 4)
run() { tracesynth bench run --dataset "$dataset" --out "$rows" --budget 100000 "$@"; }
start=$SECONDS
run --configs prior-free --beam 10 --tie-seeds "${seeds[@]}"
run --configs prior-free
for k in 0 1 2 3 5; do
    run --configs probe+traces+depth --beam 10 --tie-seeds "${seeds[@]}" --max-states "$k"
    run --configs probe+traces+depth --max-states "$k"
done
echo "ablation, prior-free: $((SECONDS - start)) s"
hysynth=(hysynth hysynth+depth hysynth+depth+smoothing hysynth+probe hysynth+traces+probe
    hysynth+probe+depth hysynth+traces+probe+depth hysynth+traces+probe+depth+smoothing)
run --configs "${hysynth[@]}" --prior stand-in --beam 10 --tie-seeds "${seeds[@]}"
run --configs "${hysynth[@]}" --prior stand-in
echo "ablation: $((SECONDS - start)) s"
tracesynth bench report "$rows" --out "$out"
if [ "$dataset" = thesis ]; then
    # The results page's tables come from the committed results, so both are made here.
    rows=$(realpath "$rows")
    cd "$(dirname "$0")/.."
    mkdir -p results
    gzip -9 -n -c "$rows" > results/thesis-ablation.jsonl.gz.tmp
    mv results/thesis-ablation.jsonl.gz.tmp results/thesis-ablation.jsonl.gz
    tracesynth bench report results/thesis-ablation.jsonl.gz --page docs/results.md
fi
