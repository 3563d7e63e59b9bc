"""The held-out table of issue 28's observation diagnostic (scripts/diag/observation.sh).

For each setting, each seed's final evaluation on the 20 held-out episodes (eval.csv),
its fraction of the causal planner's return on the same episodes (the committed
results/planner_gap/planners/single_user.csv: sum of returns over sum of the planner's),
then the mean and Student-t 95% interval over seeds. `--planners CSV` names another
planners file (e.g. results/diag_issue28/planners/5_users.csv for the 5-user runs),
`--planner clairvoyant` the other planner as the yardstick.
"""
import csv, math, pathlib, statistics, sys

# Student-t 0.975 quantiles by degrees of freedom (Welch's df is interpolated).
T_DF = [(1, 12.706), (2, 4.303), (3, 3.182), (4, 2.776), (5, 2.571), (6, 2.447), (7, 2.365), (8, 2.306),
        (9, 2.262), (10, 2.228), (12, 2.179), (15, 2.131), (20, 2.086), (30, 2.042), (1e9, 1.960)]


def t975(df):
    for (d0, t0), (d1, t1) in zip(T_DF, T_DF[1:]):
        if df <= d1:
            return t0 + (t1 - t0) * (max(df, d0) - d0) / (d1 - d0)
    return 1.960


def welch(a, b):
    """Mean difference b - a and its Welch 95% interval."""
    va, vb = statistics.variance(a) / len(a), statistics.variance(b) / len(b)
    df = (va + vb) ** 2 / (va ** 2 / (len(a) - 1) + vb ** 2 / (len(b) - 1))
    d = statistics.mean(b) - statistics.mean(a)
    h = t975(df) * math.sqrt(va + vb)
    return d, d - h, d + h

T975 = {1: 12.706, 2: 4.303, 3: 3.182, 4: 2.776, 5: 2.571, 6: 2.447, 7: 2.365, 8: 2.306, 9: 2.262}


def final_rows(root, sc):
    """Each finished seed's rows of its last evaluation (eval.csv), in seed order."""
    for d in sorted(root.glob(f"{sc}_s*")):
        if not (d / "done.json").exists():
            continue
        rows = list(csv.DictReader(open(d / "eval.csv")))
        last = max(int(r["train_episode"]) for r in rows)
        yield [r for r in rows if int(r["train_episode"]) == last]


def fractions(root, sc, causal):
    """Each finished seed's fraction of the causal planner's return, final evaluation."""
    return [sum(float(r["return"]) for r in rows) / sum(causal[int(r["episode"])] for r in rows)
            for rows in final_rows(root, sc)]


PLANNERS = "results/planner_gap/planners/single_user.csv"
PLANNER = "causal"


def causal_returns():
    """The yardstick planner's (by default the causal one's) return per held-out episode."""
    return {int(r["episode"]): float(r["return"]) for r in csv.DictReader(open(PLANNERS)) if r["planner"] == PLANNER}


def main(out, settings):
    root = pathlib.Path(out)
    causal = causal_returns()
    print(f"| observation | seeds | return | fraction of the {PLANNER} planner (per seed) | rate (Mbit/s) | energy (J/slot) | speed (m/s) | blocked | violations per episode |")
    print("|---|---|---|---|---|---|---|---|---|")
    for sc in settings:
        per = []
        for rows in final_rows(root, sc):
            m = lambda k: statistics.mean(float(r[k]) for r in rows)
            frac = sum(float(r["return"]) for r in rows) / sum(causal[int(r["episode"])] for r in rows)
            per.append((m("return"), frac, m("rate_mbps"), m("energy_j"), m("speed_m_s"), m("blocked"), m("violations")))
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
        print(f"| {sc} | {n} | {ci(0, '.2f')} | {ci(1, '.3f')} ({seeds}) | {ci(2, '.2f')} | {ci(3, '.1f')} | {ci(4, '.2f')} | {ci(5, '.3f')} | {ci(6, '.1f')} |")


def against(out, base, settings):
    """Welch differences of each setting's fraction against `base`'s."""
    root = pathlib.Path(out)
    causal = causal_returns()
    a = fractions(root, base, causal)
    print(f"| change against {base} | difference in the fraction of the causal planner |")
    print("|---|---|")
    for sc in settings:
        d, lo, hi = welch(a, fractions(root, sc, causal))
        print(f"| {sc} | {d:+.3f} [{lo:+.3f}, {hi:+.3f}] |")


if __name__ == "__main__":
    if "--planners" in sys.argv:
        i = sys.argv.index("--planners")
        PLANNERS = sys.argv[i + 1]
        del sys.argv[i:i + 2]
    if "--planner" in sys.argv:
        i = sys.argv.index("--planner")
        PLANNER = sys.argv[i + 1]
        del sys.argv[i:i + 2]
    if len(sys.argv) > 3 and sys.argv[2] == "--against":
        against(sys.argv[1], sys.argv[3], sys.argv[4:])
    else:
        main(sys.argv[1], sys.argv[2:])
