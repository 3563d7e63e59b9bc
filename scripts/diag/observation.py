"""The held-out table of issue 28's observation diagnostic (scripts/diag/observation.sh).

For each setting, each seed's final evaluation on the 20 held-out episodes (eval.csv),
its fraction of the causal planner's return on the same episodes (the committed
results/planner_gap/planners/single_user.csv: sum of returns over sum of the planner's),
then the mean and Student-t 95% interval over seeds.
"""
import csv, math, pathlib, statistics, sys

T975 = {1: 12.706, 2: 4.303, 3: 3.182, 4: 2.776, 5: 2.571, 6: 2.447, 7: 2.365, 8: 2.306, 9: 2.262}


def main(out, settings):
    root = pathlib.Path(out)
    causal = {}
    for r in csv.DictReader(open("results/planner_gap/planners/single_user.csv")):
        if r["planner"] == "causal":
            causal[int(r["episode"])] = float(r["return"])
    print("| observation | seeds | return | fraction of the causal planner (per seed) | rate (Mbit/s) | energy (J/slot) | speed (m/s) | blocked |")
    print("|---|---|---|---|---|---|---|---|")
    for sc in settings:
        per = []
        for d in sorted(root.glob(f"{sc}_s*")):
            if not (d / "done.json").exists():
                continue
            rows = list(csv.DictReader(open(d / "eval.csv")))
            last = max(int(r["train_episode"]) for r in rows)
            rows = [r for r in rows if int(r["train_episode"]) == last]
            m = lambda k: statistics.mean(float(r[k]) for r in rows)
            frac = sum(float(r["return"]) for r in rows) / sum(causal[int(r["episode"])] for r in rows)
            per.append((m("return"), frac, m("rate_mbps"), m("energy_j"), m("speed_m_s"), m("blocked")))
        if not per:
            continue
        n = len(per)

        def ci(i, fmt):
            xs = [p[i] for p in per]
            mu = statistics.mean(xs)
            if n < 2:
                return f"{mu:{fmt}}"
            h = T975[n - 1] * statistics.stdev(xs) / math.sqrt(n)
            return f"{mu:{fmt}} [{mu - h:{fmt}}, {mu + h:{fmt}}]"

        seeds = ", ".join(f"{p[1]:.3f}" for p in per)
        print(f"| {sc} | {n} | {ci(0, '.2f')} | {ci(1, '.3f')} ({seeds}) | {ci(2, '.2f')} | {ci(3, '.1f')} | {ci(4, '.2f')} | {ci(5, '.3f')} |")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2:])
