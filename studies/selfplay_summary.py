#!/usr/bin/env python3
"""Self-play's exploitability over training (docs/results/selfplay.md, opponents.md#self-play): for
each seed of studies/selfplay_study.sh, every checkpoint's exact exploitability (from
DIR/NAME-seedS.txt) against the minutes of training at which the learner wrote it (from the run's
learner log), as a percentage of random play's; the first checkpoint below 10% and 2% of it; the
worst checkpoint of the last third of training (from two thirds of the run's matches on); and the
self-play protocol's verdict (final at most 3%, the last third at most 5%, 15 minutes). Prints
markdown.

    studies/selfplay_summary.py [--dir DIR] [--name NAME | --method METHOD] [SEED...]
        (files DIR/selfplay[-NAME]-seedS.txt or DIR/METHOD-seedS.txt; default DIR
        docs/results/opponents, seeds 1 2 3)
"""
import datetime
import os
import re
import sys

args = sys.argv[1:]
name, directory = "selfplay", "docs/results/opponents"
while args[:1] in (["--name"], ["--method"], ["--dir"]):
    if args[0] == "--name":
        name = f"selfplay-{args[1]}"
    elif args[0] == "--method":
        name = args[1]
    else:
        directory = args[1]
    args = args[2:]
seeds = args or ["1", "2", "3"]
rows = {}
random_exploitability = None
for seed in seeds:
    table = open(f"{directory}/{name}-seed{seed}.txt").read()
    points = {}
    for line in table.splitlines():
        cells = [c.strip() for c in line.split("|")]
        if len(cells) > 5 and cells[1] == "random":
            random_exploitability = float(cells[4])
        match = re.search(r"match-(\d+)", line)
        if match and len(cells) > 5:
            points[int(match.group(1))] = float(cells[4])
    run = re.search(r"# self-play seed \S+: (\S+)", table).group(1)
    # The main job's learner log, or (the study before it) the single process's.
    log_path = f"{run}/logs/learner.log" if os.path.exists(f"{run}/logs/learner.log") else f"{run}.log"
    log = open(log_path).read().splitlines()
    stamp = lambda line: datetime.datetime.fromisoformat(line.split()[0].replace("Z", "+00:00"))
    start = stamp(next(l for l in log if l[:4].isdigit()))
    minutes = {}
    for line in log:
        match = re.search(r"checkpoint matches=(\d+)", line)
        if match:
            minutes[int(match.group(1))] = (stamp(line) - start).total_seconds() / 60
    rows[seed] = [(m, minutes.get(m), e) for m, e in sorted(points.items())]

print(f"Random play's exploitability: {random_exploitability:.2f} points (10%: "
      f"{random_exploitability / 10:.2f}, 5%: {random_exploitability / 20:.2f}, 3%: "
      f"{random_exploitability * 0.03:.2f}, 2%: {random_exploitability / 50:.2f}).\n")
print("| seed | final exploitability (points; % of random's) | minutes of training | first below 10% "
      "(matches, minutes) | below 10% from then on | first below 2% | at the last checkpoint "
      "within 15 minutes | worst of the last third (points; %) | verdict (3% final, 5% last third) |")
print("|---|---|---|---|---|---|---|---|---|")
met = 0
for seed, points in rows.items():
    last = points[-1]
    share = lambda e: 100 * e / random_exploitability
    def first_below(limit):
        hit = next((p for p in points if p[2] < limit), None)
        return f"{hit[0]}, {hit[1]:.1f}" if hit else "never"
    ten = random_exploitability / 10
    hit = next((i for i, p in enumerate(points) if p[2] < ten), None)
    stays = "yes" if hit is not None and all(p[2] < ten for p in points[hit:]) else "no"
    within = [p for p in points if p[1] is not None and p[1] <= 15]
    at15 = f"{within[-1][2]:.2f} ({share(within[-1][2]):.1f}%) at {within[-1][0]} matches" if within else "-"
    third = [p[2] for p in points if p[0] >= 2 * last[0] / 3]
    worst = max(third)
    meets = share(last[2]) <= 3 and share(worst) <= 5 and last[1] is not None and last[1] <= 15
    met += meets
    print(f"| {seed} | {last[2]:.2f} ({share(last[2]):.1f}%) | {last[1]:.1f} | {first_below(ten)} | "
          f"{stays} | {first_below(random_exploitability / 50)} | {at15} | {worst:.2f} ({share(worst):.1f}%) | "
          f"{'met' if meets else 'missed'} |")
print(f"\nMet by {met} of {len(rows)} seeds.")
