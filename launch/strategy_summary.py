#!/usr/bin/env python3
"""The strategy study's tables from its sweep lines (tennis-evaluator sweep --json): per policy
and skill, the mean over training seeds of win rate, serve and return point-win rates, regret
and agreement by kind of decision, each with a 95% Student-t interval over the seeds, beside the
random policy and the optimum. Usage: strategy_summary.py SWEEPS.jsonl PREFIX RUNS_DIR"""
import json
import math
import os
import re
import sys
from collections import defaultdict

T95 = {1: 12.706, 2: 4.303, 3: 3.182, 4: 2.776, 5: 2.571}
KINDS = ["serve", "return", "rally_baseline", "rally_net", "all"]


def mean_ci(values):
    n = len(values)
    m = sum(values) / n
    if n < 2:
        return m, float("nan")
    sd = math.sqrt(sum((v - m) ** 2 for v in values) / (n - 1))
    return m, T95.get(n - 1, 1.96) * sd / math.sqrt(n)


def fmt(values, scale=100.0, digits=1):
    m, h = mean_ci([scale * v for v in values])
    return f"{m:.{digits}f}" if math.isnan(h) else f"{m:.{digits}f} ± {h:.{digits}f}"


def group(policy):
    found = re.search(r"(distributed|local)-seed(\d+)", policy)
    if found:
        return f"strategy, {found.group(1)}", int(found.group(2))
    return policy, None


def main():
    sweeps, prefix, runs = sys.argv[1], sys.argv[2], sys.argv[3]
    rows = defaultdict(list)
    for line in open(sweeps):
        r = json.loads(line)
        name, seed = group(r["policy"])
        rows[(name, r["skill"])].append(r)
    order = sorted(rows, key=lambda k: (k[1], {"random": 0, "oracle": 3}.get(k[0], 1), k[0]))
    print(f"# Strategy study `{prefix}`\n")
    print("Greedy play with fatigue on; mean over training seeds (random and oracle: over the same")
    print("evaluation seeds) with 95% Student-t intervals over seeds; regret in percentage points of")
    print("point-win probability per decision, agreement in % of decisions.\n")
    print("| policy | skill | seeds | matches each | win % | serve % | return % |")
    print("|---|---|---|---|---|---|---|")
    for key in order:
        rs = rows[key]
        s = [r for r in rs]
        print(f"| {key[0]} | {key[1]:.2f} | {len(rs)} | {s[0]['matches']} | {fmt([x['win_rate'] for x in s])} "
              f"| {fmt([x['serve_win'] for x in s])} | {fmt([x['return_win'] for x in s])} |")
    print("\n| policy | skill | " + " | ".join(f"{k}: regret pp / agree %" for k in KINDS) + " |")
    print("|---|---|" + "---|" * len(KINDS))
    for key in order:
        s = [r for r in rows[key]]
        cells = []
        for k in KINDS:
            reg = [x["regret"][k]["regret"] for x in s if k in x["regret"]]
            agr = [x["regret"][k]["agreement"] for x in s if k in x["regret"]]
            cells.append(f"{fmt(reg, 100.0, 3)} / {fmt(agr)}" if reg else "–")
        print(f"| {key[0]} | {key[1]:.2f} | " + " | ".join(cells) + " |")
    print("\nPer seed, win % at 0.90 / 1.00 / 0.70:\n")
    for name in sorted({k[0] for k in rows if k[0].startswith("strategy")}):
        per_seed = defaultdict(dict)
        for (n, skill), rs in rows.items():
            if n == name:
                for r in rs:
                    per_seed[group(r["policy"])[1]][skill] = 100 * r["win_rate"]
        for seed, by_skill in sorted(per_seed.items()):
            values = " / ".join(f"{by_skill.get(s, float('nan')):.1f}" for s in (0.9, 1.0, 0.7))
            print(f"- {name}, seed {seed}: {values}")
    print("\nWall time per run (s):\n")
    for entry in sorted(os.listdir(runs)):
        path = os.path.join(runs, entry, "wall_seconds")
        if entry.startswith(prefix) and os.path.exists(path):
            print(f"- {entry}: {open(path).read().strip()}")


main()
