#!/usr/bin/env python3
"""Every learner's held-out fraction of the causal planner, per study and scenario, read
from the committed summaries: `python3 scripts/fractions.py [REV]` prints a Markdown
table of the working tree's fractions, and with a git revision REV (e.g. the commit
before the yardstick changed) the fractions that REV's summaries gave beside them."""
import glob, os, re, subprocess, sys

def tables(text):
    """{(scenario, policy): (fraction of causal, its 95% CI text)} of one summary.md."""
    out, scenario, cols = {}, None, None
    for line in text.splitlines():
        if line.startswith("## "):
            scenario, cols = line[3:].strip(), None
        elif line.startswith("| policy |"):
            cols = [c.strip() for c in line.strip("|").split("|")]
        elif cols and line.startswith("| ") and not line.startswith("|---"):
            cells = [c.strip() for c in line.strip("|").split("|")]
            if len(cells) != len(cols) or "fraction of causal [95% CI]" not in cols:
                continue
            cell = cells[cols.index("fraction of causal [95% CI]")]
            ret = cells[cols.index("return [95% CI]")]
            out[(scenario or "-", cells[0])] = (cell, ret)
        elif not line.startswith("|"):
            cols = None if line.strip() else cols
    return out

def main():
    rev = sys.argv[1] if len(sys.argv) > 1 else None
    print("| study | scenario | policy | held-out return | fraction of the causal planner |" + (f" at {rev} |" if rev else ""))
    print("|---|---|---|---|---|" + ("---|" if rev else ""))
    for path in sorted(glob.glob("results/*/summary.md")):
        study = path.split("/")[1]
        now = tables(open(path).read())
        old = {}
        if rev:
            try:
                old = tables(subprocess.run(["git", "show", f"{rev}:{path}"], capture_output=True, text=True, check=True).stdout)
            except subprocess.CalledProcessError:
                pass
        for (sc, pol), (frac, ret) in now.items():
            row = f"| {study} | {sc} | {pol} | {ret.split(' ')[0]} | {frac} |"
            if rev:
                row += f" {old.get((sc, pol), ('-', ''))[0]} |"
            print(row)

main()
