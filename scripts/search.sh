#!/usr/bin/env bash
# The results page's search tables: the search keyed by trace signatures beside today's exact
# enumeration and the thesis' beam (width 10), prior-free, on the same problems with the same
# limits in the same run, one results file per set:
# - the thesis' own problems and the standard set: budget 100,000 programs, depth 8 (the
#   thesis'), at most 40 nodes (the thesis' beam kept shapes of at most 12);
# - the karel-package sets: budget 1,000,000 programs, depth 12 and 46 nodes (the deep set's
#   deepest and largest reference), 2 s per search.
# Then the committed results/search-*.jsonl.gz and the results page's tables from them. Resumable: a
# rerun skips finished rows. Usage: bash scripts/search.sh [DIR]
set -euo pipefail
mkdir -p "${1:-search}"
out=$(cd "${1:-search}" && pwd)
configs=(baseline probe+traces+depth signatures probe+traces+depth+signatures)
beamed=(baseline probe+traces+depth)
start=$SECONDS
run() {
    local set=$1
    shift
    tracesynth bench run --dataset "$set" --out "$out/$set.jsonl" --configs "${configs[@]}" "$@"
    tracesynth bench run --dataset "$set" --out "$out/$set.jsonl" --configs "${beamed[@]}" \
        --beam 10 "$@"
    echo "$set: $((SECONDS - start)) s"
}
run thesis --budget 100000 --max-depth 8 --max-size 40
run standard --budget 100000 --max-depth 8 --max-size 40
for set in karel-package-shallow karel-package-deep; do
    run "$set" --budget 1000000 --max-depth 12 --max-size 46 --time-limit 2
done
cd "$(dirname "$0")/.."
mkdir -p results
for set in thesis standard karel-package-shallow karel-package-deep; do
    gzip -9 -n -c "$out/$set.jsonl" > "results/search-$set.jsonl.gz.tmp"
    mv "results/search-$set.jsonl.gz.tmp" "results/search-$set.jsonl.gz"
    tracesynth bench report "results/search-$set.jsonl.gz" --page docs/results.md --section "search-$set"
done
