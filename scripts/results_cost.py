#!/usr/bin/env python3
"""The CPU cost of the committed full-budget runs, from each run's done.json.

    python3 scripts/results_cost.py [RESULTS]      (default: results)

Every run is single-threaded, so its `wall_s` is its CPU time. A run that two
studies share (the same variant.toml, scenario.toml and seed, e.g. EPPO on one
user in `ablation` and `single_user`) is trained once and counted once.
"""
import hashlib
import json
import pathlib
import sys
from collections import defaultdict

root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "results")
seen = {}
per_study = defaultdict(lambda: [0, 0.0, 0])  # runs, CPU s, runs reused from another study
# The order the studies were trained in, so that a shared run counts for the first.
ORDER = ["ablation", "user_count", "irs_elements", "single_user", "multi_user"]
rank = lambda p: (ORDER.index(p.parent.parent.name) if p.parent.parent.name in ORDER else len(ORDER), str(p))
for done in sorted(root.glob("*/*/done.json"), key=rank):
    run = done.parent
    key = hashlib.sha256(
        (run / "variant.toml").read_bytes() + (run / "scenario.toml").read_bytes()
        + run.name.rsplit("__s", 1)[1].encode()
    ).hexdigest()
    d = json.loads(done.read_text())
    study = per_study[run.parent.name]
    study[0] += 1
    if key in seen:
        study[2] += 1
        continue
    seen[key] = run
    study[1] += d["wall_s"]
total = sum(s[1] for s in per_study.values())
print(f"{'study':<14} {'runs':>5} {'reused':>7} {'CPU h':>7}")
for name, (runs, cpu, reused) in per_study.items():
    print(f"{name:<14} {runs:>5} {reused:>7} {cpu / 3600:>7.2f}")
print(f"{'total':<14} {len(seen):>5} {'':>7} {total / 3600:>7.2f}  (distinct runs; "
      f"{total / 7200:.2f} h of wall time at two runs at a time on 2 cores)")
