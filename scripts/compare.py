#!/usr/bin/env python3
"""Differences between two variants of a committed study, with Welch 95% intervals.

    python3 scripts/compare.py results/single_user eppo ppo [ppo_pc ...]

For every variant after the first, prints (first - other) for the return, the rate,
the energy per slot and the violations per episode: each seed's mean over its last
100 episodes, then the difference of the seed means with Welch's 95% interval
(Satterthwaite degrees of freedom), the same statistic as `docs/reproduction.md`
uses for its pairwise verdicts. A difference whose interval excludes 0 is beyond
the seed spread. Only the standard library is needed.
"""
import csv
import gzip
import math
import pathlib
import sys

LAST = 100


def seed_means(study, variant, scenario):
    runs = sorted(p for p in study.glob(f"{variant}__*__s*") if (p / "episodes.csv.gz").exists())
    if scenario:
        runs = [p for p in runs if p.name.split("__")[1] == scenario]
    if not runs:
        sys.exit(f"no finished runs of variant {variant!r} in {study}")
    if len(runs) < 2:
        sys.exit(f"variant {variant!r} in {study} has {len(runs)} finished run; an interval needs 2 or more seeds")
    out = {"return": [], "rate": [], "energy/slot": [], "violations": []}
    for run in runs:
        rows = list(csv.DictReader(gzip.open(run / "episodes.csv.gz", "rt")))[-LAST:]
        mean = lambda f: sum(f(r) for r in rows) / len(rows)
        out["return"].append(mean(lambda r: float(r["return"])))
        out["rate"].append(mean(lambda r: float(r["rate_mbps"])))
        out["energy/slot"].append(mean(lambda r: float(r["energy_j"]) / float(r["length"])))
        out["violations"].append(mean(lambda r: float(r["violations"])))
    return [p.name for p in runs], out


def t_quantile(p: float, df: float) -> float:
    """The p-quantile of Student's t with df (real) degrees of freedom, by bisection."""
    pdf = lambda x: math.exp(math.lgamma((df + 1) / 2) - math.lgamma(df / 2)
                             - 0.5 * math.log(df * math.pi) - (df + 1) / 2 * math.log1p(x * x / df))
    def cdf(x: float, n: int = 2000) -> float:  # Simpson on [0, x], x >= 0
        h = x / n
        s = pdf(0) + pdf(x) + sum((4 if i % 2 else 2) * pdf(i * h) for i in range(1, n))
        return 0.5 + s * h / 3
    lo, hi = 0.0, 100.0
    for _ in range(60):
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if cdf(mid) < p else (lo, mid)
    return (lo + hi) / 2


def welch(a, b):
    ma, mb = sum(a) / len(a), sum(b) / len(b)
    va = sum((x - ma) ** 2 for x in a) / (len(a) - 1)
    vb = sum((x - mb) ** 2 for x in b) / (len(b) - 1)
    se2 = va / len(a) + vb / len(b)
    if se2 == 0:
        return ma - mb, ma - mb, ma - mb
    df = se2 ** 2 / ((va / len(a)) ** 2 / (len(a) - 1) + (vb / len(b)) ** 2 / (len(b) - 1))
    h = t_quantile(0.975, df) * math.sqrt(se2)
    return ma - mb, ma - mb - h, ma - mb + h


def main():
    args = sys.argv[1:]
    scenario = None
    if args[:1] == ["--scenario"]:
        scenario, args = args[1], args[2:]
    if len(args) < 3:
        sys.exit(__doc__)
    study, first, others = pathlib.Path(args[0]), args[1], args[2:]
    names, a = seed_means(study, first, scenario)
    print(f"{first}: {', '.join(names)}")
    for other in others:
        names, b = seed_means(study, other, scenario)
        print(f"\n{first} - {other} ({', '.join(names)}):")
        for k in a:
            d, lo, hi = welch(a[k], b[k])
            mark = "beyond the spread" if lo > 0 or hi < 0 else "inside the spread"
            print(f"  {k:<12} {d:+10.3f} [{lo:+.3f}, {hi:+.3f}]  {mark}")


if __name__ == "__main__":
    main()
