#!/usr/bin/env python3
"""The targets of the strategy preset, one row per training seed, from the seed-S.txt files that
launch/strategy_seeds.sh writes: training seconds, the exact gap at 0.70 / 0.90 / 1.00, regret and
agreement by decision at 0.90, the sampled win rate's interval against the optimum's, and whether
the seed meets every target (gap at most 0.3 points at each skill, regret at most 0.01 pp,
agreement at least 99.5% at the net and 80% at the baseline, the optimum's win rate inside each
interval).

    launch/strategy_summary.py DIR [DIR ...]
"""
import re
import sys
from pathlib import Path

SKILLS = ("0.70", "0.90", "1.00")
NAN = float("nan")


def cells(line):
    return [c.strip() for c in line.strip().strip("|").split("|")]


def agreement(kind):
    return "–" if kind[1] != kind[1] else f"{kind[1]:.1f}"


def seed_row(path):
    text = path.read_text()
    training = re.search(r"^training: (\d+) s", text, re.M)
    gaps, wins, oracle_wins, regret = {}, {}, {}, None
    for line in text.splitlines():
        if not line.startswith("|"):
            continue
        c = cells(line)
        if len(c) < 4 or c[1] not in SKILLS:
            continue
        skill = c[1]
        if c[0].startswith("dqn:") and len(c) == 6 and re.fullmatch(r"-?\d+\.\d+", c[4]):
            gaps[skill] = float(c[4])
        elif c[0].startswith("dqn:") and "/" in c[6] and len(c) == 7:
            if skill == "0.90":
                # A decision the policy never met (the net, where it never goes) reads "–".
                regret = [
                    tuple(float(x) for x in cell.split(" / ")) if "/" in cell else (NAN, NAN)
                    for cell in c[2:7]
                ]
        elif len(c) >= 4 and c[2] == "4000":
            match = re.match(r"([\d.]+) \(([\d.]+)–([\d.]+)\)", c[3])
            if match:
                value = tuple(float(x) for x in match.groups())
                if c[0].startswith("dqn:"):
                    wins[skill] = value
                elif c[0] == "oracle":
                    oracle_wins[skill] = value[0]
    if regret is None or len(gaps) < 3:
        return None
    inside = all(wins[s][1] <= oracle_wins[s] <= wins[s][2] for s in SKILLS)
    serve, ret, baseline, net, overall = regret
    meets = (
        all(gaps[s] <= 0.3 for s in SKILLS)
        and overall[0] <= 0.01
        and net[1] >= 99.5
        and baseline[1] >= 80.0
        and inside
    )
    return (
        f"| {path.stem.removeprefix('seed-')} | {training.group(1) if training else '?'} s "
        f"| {' / '.join(f'{gaps[s]:.2f}' for s in SKILLS)} | {overall[0]:.3f} "
        f"| {' / '.join(agreement(kind) for kind in (serve, ret, baseline, net))} "
        f"| {wins['0.90'][0]:.2f} ({wins['0.90'][1]:.2f}–{wins['0.90'][2]:.2f}) "
        f"| {'yes' if inside else 'no'} | {'yes' if meets else 'no'} |"
    )


def main():
    if len(sys.argv) < 2:
        sys.exit("usage: launch/strategy_summary.py DIR [DIR ...]")
    for directory in map(Path, sys.argv[1:]):
        seeds = sorted(directory.glob("seed-*.txt"), key=lambda p: int(p.stem.split("-")[1]))
        if not seeds:
            sys.exit(f"error: {directory} holds no seed-S.txt")
        print(f"\n{directory}\n")
        print(
            "| seed | training | exact gap pp 0.70 / 0.90 / 1.00 | regret pp 0.90 "
            "| agreement % serve / return / baseline / net | win % 0.90 (95% CI) "
            "| optimum inside every CI | meets every target |"
        )
        print("|---|---|---|---|---|---|---|---|")
        for path in seeds:
            row = seed_row(path)
            print(row if row else f"| {path.stem} | (unfinished) |")


if __name__ == "__main__":
    main()
