#!/usr/bin/env bash
# Recomputes the reference planners of every committed study (results/*/planners/),
# each distinct scenario once, from the scenario its identity file names; studies
# that share a scenario get the same files (run_planners would keep them: their
# identities match). The learners' runs are untouched: only planners/ changes.
# Then redraw the summaries: cargo run --release --example ablation -- --plot-only --out results
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=${JOBS:-2}
tmp=$(mktemp -d)
cargo build --release --quiet --example planners_on
python3 - "$tmp" <<'PY' > "$tmp/plan.txt"
import json, glob, sys
groups = {}
for j in sorted(glob.glob('results/*/planners/*.json')):
    d = json.load(open(j))
    groups.setdefault(json.dumps(d['scenario'], sort_keys=True), []).append(j)
for i, (key, files) in enumerate(sorted(groups.items(), key=lambda kv: len(json.loads(kv[0])['users_m']))):
    path = f"{sys.argv[1]}/scenario_{i}.json"
    open(path, 'w').write(key)
    print(path, ' '.join(files))
PY
while read -r scenario first rest; do
    dir=$(dirname "$(dirname "$first")")
    name=$(basename "$first" .json)
    t0=$SECONDS
    target/release/examples/planners_on --scenario "$scenario" --name "$name" --out "$dir" --jobs "$jobs"
    echo "$first: $((SECONDS - t0)) s"
    for other in $rest; do
        cp "${first%.json}.csv" "${other%.json}.csv"
        cp "$first" "$other"
    done
done < "$tmp/plan.txt"
rm -rf "$tmp"
