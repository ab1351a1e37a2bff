#!/usr/bin/env python3
"""The game's bracket as a table, from the JSON lines `studies/game_optimum.sh` appends to
docs/results/game-optimum/bracket.jsonl: per play valued (the game's optimum, the point optimum's
play), match length, skill and grid spacing, the lower
bound (opponent's fatigue rounded down), the estimate (interpolated), the upper bound (rounded
up), the width, the solves' time, and the largest breach of the bounds' premise (the value falling
as the opponent tires) over every table of the three solves. Then the sampled check from
docs/results/game-optimum/sample.jsonl (`tennis-solve sample`): each play's sampled match-win
with its 95% interval beside its finest bracket (or estimate), the paired gain, and the shares of
the approach and the lob among the agent's shots. Then the product's seeds
(docs/results/game-optimum/product/seed-S.jsonl, `studies/game_optimum_product.sh`) beside both
optima sampled on the same match seeds.

    studies/game_optimum_summary.py [BRACKET_FILE [SAMPLE_FILE]]
"""
import glob
import json
import sys
from collections import defaultdict

path = sys.argv[1] if len(sys.argv) > 1 else "docs/results/game-optimum/bracket.jsonl"
sample_path = sys.argv[2] if len(sys.argv) > 2 else "docs/results/game-optimum/sample.jsonl"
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


def finest(policy, best_of, skill):
    """A play's finest bracket as text, [lower, upper] (spacing), where one was solved; else the
    estimate of its finest grid."""
    grids = sorted((k[3], by) for k, by in solves.items() if k[:3] == (policy, best_of, skill))
    brackets = [(spacing, by) for spacing, by in grids if "down" in by and "up" in by]
    if brackets:
        spacing, by = brackets[0]
        low, high = by["down"]["match_win"], by["up"]["match_win"]
        return f"[{100 * low:.3f}, {100 * high:.3f}] ({spacing:g})", (low, high)
    if grids:
        spacing, by = grids[0]
        return f"{100 * by['interpolate']['match_win']:.3f} est. ({spacing:g})", None
    return "-", None


APPROACH, LOB = 8, 9
print()
print("| best of | skill | player's grid | matches each | the optimum, sampled % | its solve's estimate % "
      "| its bracket | inside | the point optimum, sampled % | its bracket | inside | paired gain (points) "
      "| approach / lob, % of the optimum's shots | approach / lob, % of the point optimum's shots |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
for line in open(sample_path):
    r = json.loads(line)
    cells = []
    for play, key in (("optimum", "optimum"), ("point-optimum", "point_optimum")):
        rate, half = r[key]["rate"], r[key]["half_width"]
        text, bounds = finest(play, r["best_of"], r["skill"])
        inside = "-" if bounds is None else ("yes" if bounds[0] <= rate <= bounds[1] else "no")
        cells += [f"{100 * rate:.3f} ± {100 * half:.3f}"]
        if play == "optimum":
            cells += [f"{100 * r['estimate']:.3f}"]
        cells += [text, inside]
    shares = [f"{100 * r[k]['action_shares'][APPROACH]:.1f} / {100 * r[k]['action_shares'][LOB]:.1f}"
              for k in ("optimum", "point_optimum")]
    print(f"| {r['best_of']} | {r['skill']:.2f} | {r['spacing']:g} | {r['matches']:,} | " + " | ".join(cells)
          + f" | {100 * r['gain']:+.3f} ± {100 * r['gain_half_width']:.3f} | {shares[0]} | {shares[1]} |")

samples = {(r["best_of"], r["skill"]): r for r in map(json.loads, open(sample_path))}
products = sorted(glob.glob("docs/results/game-optimum/product/seed-*.jsonl"))
if products:
    print()
    print("| seed | sampled % (95%) | fatigue-free exact % (shown fatigue 1) | the game's optimum, sampled % "
          "| the point optimum, sampled % | short of the game's optimum (points) | approach / lob % of rally shots |")
    print("|---|---|---|---|---|---|---|")
for path in products:
    r = json.loads(open(path).readline())
    seed = path.rsplit("seed-", 1)[1].removesuffix(".jsonl")
    best = samples[(r["config"]["best_of"], r["skill"])]
    exact = next(x["match_win"] for x in r["policy_exact"]["readings"] if x["fatigue"] == 1.0)
    rally = r["action_usage"]["rally"]
    low, high = r["win_ci95"]
    print(f"| {seed} | {100 * r['win_rate']:.2f} ({100 * low:.2f}-{100 * high:.2f}) | {100 * exact:.2f} "
          f"| {100 * best['optimum']['rate']:.2f} | {100 * best['point_optimum']['rate']:.2f} "
          f"| {100 * (best['optimum']['rate'] - r['win_rate']):.2f} "
          f"| {100 * rally['approach_net']:.1f} / {100 * rally['defensive_lob']:.1f} |")
