"""The study-style table of issue 28's runs: for each folder pattern, each run's final
evaluation on the held-out episodes (the last `train_episode` of its eval.csv), then
the mean and 95% interval (Student's t) over the runs of return, rate, energy, speed,
blocked fraction and violations per episode.

    python3 scripts/diag/table.py "results/diag_issue28/teacher_vel_s*" ...
"""

from __future__ import annotations

import csv
import glob
import math
import statistics as st
import sys

COLUMNS = ["return", "rate_mbps", "energy_j", "speed_m_s", "blocked", "violations"]
# Two-sided 95% Student's t by degrees of freedom.
T95 = {1: 12.706, 2: 4.303, 3: 3.182, 4: 2.776, 5: 2.571, 6: 2.447, 7: 2.365, 8: 2.306, 9: 2.262}


def final_rows(path: str) -> list[dict]:
    rows = list(csv.DictReader(open(path)))
    last = max(int(r["train_episode"]) for r in rows)
    return [r for r in rows if int(r["train_episode"]) == last]


def main() -> None:
    for pattern in sys.argv[1:]:
        runs = sorted(glob.glob(pattern))
        if not runs:
            sys.exit(f"no runs match {pattern}")
        print(f"{pattern}: {len(runs)} runs")
        for c in COLUMNS:
            v = [st.mean(float(r[c]) for r in final_rows(f"{d}/eval.csv")) for d in runs]
            m = st.mean(v)
            h = T95[len(v) - 1] * st.stdev(v) / math.sqrt(len(v)) if len(v) > 1 else float("nan")
            print(f"  {c}: {m:.3f} [{m - h:.3f}, {m + h:.3f}]  per run {[round(x, 3) for x in v]}")


if __name__ == "__main__":
    main()
