#!/usr/bin/env python3
"""The flight of each variant's final policy, from the runs' evaluation trajectories
(`trajectory.csv`: one episode per run, reset with child_seed(seed, Evaluation, 0)):
mean speed, energy per slot, altitude, users served per slot (rate > 0) and the share
of user-slots blocked, averaged over the runs (seeds) of each variant.

    python3 scripts/diag/behaviour.py results/single_user results/multi_user --scenario 5_users
"""
import argparse, csv, glob, math, os

def one(path):
    rows = list(csv.DictReader(open(path)))[1:]  # row 0 is the reset
    users = sorted({k.split("_")[0] for k in rows[0] if k.startswith("u") and k.endswith("_rate_mbps")})
    prev = None
    speed = energy = alt = served = 0.0
    first = list(csv.DictReader(open(path)))[0]
    prev = [float(first[c]) for c in ("uav_x", "uav_y", "uav_z")]
    for r in rows:
        p = [float(r[c]) for c in ("uav_x", "uav_y", "uav_z")]
        speed += math.dist(p, prev)
        prev = p
        energy += float(r["energy_j"])
        alt += p[2]
        served += sum(float(r[f"{u}_rate_mbps"]) > 0 for u in users)
    n = len(rows)
    return speed / n, energy / n, alt / n, served / n, 1 - served / (n * len(users))

ap = argparse.ArgumentParser()
ap.add_argument("studies", nargs="+")
ap.add_argument("--scenario", default=None)
a = ap.parse_args()
print("| study | variant | runs | speed (m/s) | energy (J/slot) | altitude (m) | users served/slot | blocked |")
print("|---|---|---|---|---|---|---|---|")
for study in a.studies:
    by = {}
    for d in sorted(glob.glob(f"{study}/*__*__s*/trajectory.csv")):
        variant, scenario, _ = os.path.basename(os.path.dirname(d)).split("__")
        if a.scenario and scenario != a.scenario:
            continue
        by.setdefault(variant, []).append(one(d))
    for v, xs in by.items():
        m = [sum(x[i] for x in xs) / len(xs) for i in range(5)]
        print(f"| {os.path.basename(study)} | {v} | {len(xs)} | {m[0]:.2f} | {m[1]:.1f} | {m[2]:.1f} | {m[3]:.2f} | {m[4]:.3f} |")
