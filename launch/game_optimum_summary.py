#!/usr/bin/env python3
"""The game's bracket as a table, from the JSON lines `launch/game_optimum.sh` appends to
docs/results/game-optimum/bracket.jsonl: per play valued (the game's optimum, the point optimum's
play), match length, skill and grid spacing, the lower
bound (opponent's fatigue rounded down), the estimate (interpolated), the upper bound (rounded
up), the width, the solves' time, and the largest breach of the bounds' premise (the value falling
as the opponent tires) over every table of the three solves.

    launch/game_optimum_summary.py [FILE]
"""
import json
import sys
from collections import defaultdict

path = sys.argv[1] if len(sys.argv) > 1 else "docs/results/game-optimum/bracket.jsonl"
solves = defaultdict(dict)
for line in open(path):
    r = json.loads(line)
    policy = r.get("policy", "optimum")
    solves[(policy, r["best_of"], r["skill"], r["spacing"])][r["rounding"]] = r

print("| play | best of | skill | spacing (grid points) | lower % | estimate % | upper % | width (points) "
      "| seconds (its solves, 2 threads) | premise breach |")
print("|---|---|---|---|---|---|---|---|---|---|")
for (policy, best_of, skill, spacing), by in sorted(
        solves.items(), key=lambda kv: (kv[0][0], kv[0][1], kv[0][2], -kv[0][3])):
    cell = lambda k: f"{100 * by[k]['match_win']:.3f}" if k in by else "-"
    width = (f"{100 * (by['up']['match_win'] - by['down']['match_win']):.3f}"
             if "up" in by and "down" in by else "-")
    seconds = sum(r["seconds"] for r in by.values())
    breach = max(r["monotone_breach"]["opponent"] for r in by.values())
    points = round(1 / spacing) + 1
    print(f"| {policy} | {best_of} | {skill:.2f} | {spacing:g} ({points}) | {cell('down')} | {cell('interpolate')} "
          f"| {cell('up')} | {width} | {seconds:.0f} | {breach:.1e} |")
