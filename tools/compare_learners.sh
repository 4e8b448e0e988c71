#!/usr/bin/env bash
# Side-by-side fit times of dagger-lab's learners and scikit-learn's on the same shapes, on one
# machine, with the ratio. The two libraries take turns shape by shape, ROUNDS rounds of REPEATS
# fits a shape each, so that a slow spell of a shared machine falls on both: the table gives each
# library's median over its rounds, the median of the rounds' ratios and their range.
# Needs `pip install scikit-learn`.
set -euo pipefail
cd "$(dirname "$0")/.."
repeats=${REPEATS:-3}
rounds=${ROUNDS:-5}
cargo build --release --quiet
ours=$(mktemp)
theirs=$(mktemp)
trap 'rm -f "$ours" "$theirs"' EXIT
for round in $(seq "$rounds"); do
    # Shape by shape, ours then theirs, so that the two fits of a pair are minutes apart at most.
    for shape in ridge svm-sparse-4 ovo-26; do
        only=$shape
        # The refit is ours alone: scikit-learn's counterpart is its ridge fit.
        [ "$shape" = ridge ] && only=ridge,ridge-refit
        ./target/release/dagger-lab bench learners --json --repeats "$repeats" --only "$only" |
            sed "s/^{/{\"round\":$round,/" >>"$ours"
        python3 tools/sklearn_bench.py --repeats "$repeats" --only "$shape" |
            sed "s/^{/{\"round\":$round,/" >>"$theirs"
    done
done
python3 - "$ours" "$theirs" "$rounds" "$repeats" <<'PY'
import json, statistics, sys
ours = [json.loads(line) for line in open(sys.argv[1])]
theirs = [json.loads(line) for line in open(sys.argv[2])]
print(f"{sys.argv[3]} rounds of {sys.argv[4]} fits a shape, each library's median over its rounds:")
print(f"{'shape':>13} {'dagger-lab s':>13} {'sklearn s':>10} {'speed-up':>9} {'range':>12} {'quality (ours / sklearn)':>26}")
for name in dict.fromkeys(o["name"] for o in ours):
    # scikit-learn has no incremental ridge: its refit is a fit on the whole aggregate.
    their_name = "ridge" if name == "ridge-refit" else name
    mine = {o["round"]: o for o in ours if o["name"] == name}
    other = {t["round"]: t for t in theirs if t["name"] == their_name}
    ratios = [other[r]["seconds"] / mine[r]["seconds"] for r in mine]
    o, t = mine[max(mine)], other[max(other)]
    key = "r2" if "r2" in o else "accuracy"
    ours_s = statistics.median(m["seconds"] for m in mine.values())
    theirs_s = statistics.median(m["seconds"] for m in other.values())
    spread = f"{min(ratios):.1f}-{max(ratios):.1f}x"
    quality = f"{key} {o[key]:.4f} / {t[key]:.4f}"
    print(f"{name:>13} {ours_s:>13.3f} {theirs_s:>10.3f} {statistics.median(ratios):>8.1f}x {spread:>12} {quality:>26}")
PY
