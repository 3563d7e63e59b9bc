#!/usr/bin/env python3
"""Issue 39's diagnostics table: for each setting (a prefix of run folders), its
runs' final policies on the 20 held-out episodes (eval.csv, last evaluation): the
fraction of the causal and of the clairvoyant planner's return on the same episodes
(mean and Student-t 95% interval over seeds), speed, energy, altitude (from each
run's evaluation trajectory, trajectory.csv), blocked fraction, users served per slot
(users x (1 - blocked)), wall violations per episode, and the cost to train: CPU
hours (done.json's wall time, the teacher's included, one core each) and env steps
(the teacher's labelled steps plus the training steps).

    python3 scripts/diag/issue39.py --planners results/planner_gap/planners/single_user.csv --users 1 \\
        results/single_user/airis_dagger__single_user_ results/diag_issue39/airis_dagger_9000_
"""
import argparse, csv, glob, json, math, os, statistics

T975 = {1: 12.706, 2: 4.303, 3: 3.182, 4: 2.776, 5: 2.571, 6: 2.447, 7: 2.365, 8: 2.306, 9: 2.262}


def interval(xs):
    m = statistics.mean(xs)
    if len(xs) < 2:
        return m, m, m
    h = T975.get(len(xs) - 1, 1.96) * statistics.stdev(xs) / math.sqrt(len(xs))
    return m, m - h, m + h


def altitude(path):
    if not os.path.exists(path):
        return float("nan")
    rows = list(csv.DictReader(open(path)))[1:]
    return sum(float(r["uav_z"]) for r in rows) / max(len(rows), 1)


ap = argparse.ArgumentParser()
ap.add_argument("settings", nargs="+", help="run-folder prefixes: PREFIX + 's<seed>'")
ap.add_argument("--planners", required=True)
ap.add_argument("--users", type=int, default=1)
a = ap.parse_args()
planner = {}
for r in csv.DictReader(open(a.planners)):
    planner.setdefault(r["planner"], {})[int(r["episode"])] = float(r["return"])
print("| setting | seeds | return | fraction of the causal planner (per seed) | of the clairvoyant | speed (m/s) "
      "| energy (J/slot) | altitude (m) | blocked | users served/slot | violations/episode | CPU-hours per run "
      "| env steps per run |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
for prefix in a.settings:
    runs = sorted((d for d in glob.glob(prefix + "s*") if os.path.exists(os.path.join(d, "done.json"))),
                  key=lambda d: int(d.rsplit("s", 1)[1]))
    if not runs:
        continue
    cols = {k: [] for k in ("ret", "causal", "clair", "speed", "energy", "alt", "blocked", "viol", "cpu", "steps")}
    for d in runs:
        rows = list(csv.DictReader(open(os.path.join(d, "eval.csv"))))
        last = max(int(r["train_episode"]) for r in rows)
        rows = [r for r in rows if int(r["train_episode"]) == last]
        mean = lambda k: sum(float(r[k]) for r in rows) / len(rows)
        ret = sum(float(r["return"]) for r in rows)
        cols["ret"].append(ret / len(rows))
        cols["causal"].append(ret / sum(planner["causal"][int(r["episode"])] for r in rows))
        cols["clair"].append(ret / sum(planner["clairvoyant"][int(r["episode"])] for r in rows))
        for k, c in (("speed", "speed_m_s"), ("energy", "energy_j"), ("blocked", "blocked"), ("viol", "violations")):
            cols[k].append(mean(c))
        cols["alt"].append(altitude(os.path.join(d, "trajectory.csv")))
        done = json.load(open(os.path.join(d, "done.json")))
        t = json.load(open(os.path.join(d, "teacher.json"))) if os.path.exists(os.path.join(d, "teacher.json")) else {}
        # done.json's wall time includes the teacher's (teacher.json's wall_s).
        cols["cpu"].append(done["wall_s"] / 3600)
        cols["steps"].append(done["steps"] + t.get("steps", 0))
    m = {k: statistics.mean(v) for k, v in cols.items()}
    f, lo, hi = interval(cols["causal"])
    per = ", ".join(f"{x:.3f}" for x in cols["causal"])
    print(f"| {os.path.basename(prefix.rstrip('_'))} | {len(runs)} | {m['ret']:.2f} | **{f:.3f}** [{lo:.3f}, {hi:.3f}] ({per}) "
          f"| {m['clair']:.3f} | {m['speed']:.2f} | {m['energy']:.1f} | {m['alt']:.1f} | {m['blocked']:.3f} "
          f"| {a.users * (1 - m['blocked']):.2f} | {m['viol']:.1f} | {m['cpu']:.3f} | {m['steps']:,.0f} |")
