#!/usr/bin/env python3
"""Prints a table of cargo-mutants outcomes (one outcomes.json per file) and
lists every missed mutant and timeout. Score = caught / viable, where viable
excludes mutants that do not build; a timeout is listed, not counted as caught."""
import json
import sys
from collections import defaultdict


def main(paths):
    rows = []
    missed = []
    for path in paths:
        with open(path) as f:
            d = json.load(f)
        per_file = defaultdict(lambda: defaultdict(int))
        for o in d["outcomes"]:
            m = o["scenario"]
            if not isinstance(m, dict) or "Mutant" not in m:
                continue  # the unmutated baseline
            m = m["Mutant"]
            per_file[m["file"]][o["summary"]] += 1
            if o["summary"] in ("MissedMutant", "Timeout"):
                missed.append((o["summary"], m["name"]))
        for file, c in per_file.items():
            rows.append((file, c["CaughtMutant"], c["MissedMutant"], c["Timeout"], c["Unviable"]))
    print(f"{'file':34} {'caught':>6} {'missed':>6} {'timeout':>7} {'unviable':>8} {'score':>6}")
    tot = [0, 0, 0, 0]
    for file, *c in sorted(rows):
        viable = c[0] + c[1] + c[2]
        score = f"{100 * c[0] / viable:.1f}%" if viable else "-"
        print(f"{file:34} {c[0]:6} {c[1]:6} {c[2]:7} {c[3]:8} {score:>6}")
        tot = [a + b for a, b in zip(tot, c)]
    viable = tot[0] + tot[1] + tot[2]
    if viable:
        print(f"{'all':34} {tot[0]:6} {tot[1]:6} {tot[2]:7} {tot[3]:8} {100 * tot[0] / viable:5.1f}%")
    for kind, name in missed:
        print(f"{'MISSED ' if kind == 'MissedMutant' else 'TIMEOUT'} {name}")


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit("usage: mutants-summary.py OUTCOMES.json...")
    main(sys.argv[1:])
