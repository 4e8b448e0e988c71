#!/usr/bin/env bash
# Side-by-side fit times of dagger-lab's learners and scikit-learn's on the same shapes, in one
# run on one machine, with the ratio. Needs `pip install scikit-learn`.
set -euo pipefail
cd "$(dirname "$0")/.."
repeats=${REPEATS:-3}
cargo build --release --quiet
ours=$(./target/release/dagger-lab bench learners --json --repeats "$repeats")
theirs=$(python3 tools/sklearn_bench.py --repeats "$repeats")
python3 - "$ours" "$theirs" <<'PY'
import json, sys
ours = {r["name"]: r for r in map(json.loads, sys.argv[1].splitlines())}
theirs = {r["name"]: r for r in map(json.loads, sys.argv[2].splitlines())}
print(f"{'shape':>13} {'dagger-lab s':>13} {'sklearn s':>10} {'speed-up':>9} {'quality (ours / sklearn)':>26}")
for name, o in ours.items():
    # scikit-learn has no incremental ridge: its refit is a fit on the whole aggregate.
    t = theirs["ridge" if name == "ridge-refit" else name]
    key = "r2" if "r2" in o else "accuracy"
    print(f"{name:>13} {o['seconds']:>13.3f} {t['seconds']:>10.3f} {t['seconds'] / o['seconds']:>8.1f}x {key + ' ' + format(o[key], '.4f') + ' / ' + format(t[key], '.4f'):>26}")
PY
