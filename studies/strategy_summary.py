#!/usr/bin/env python3
"""The targets of the strategy preset, one row per training seed, from the seed-S.txt files that
studies/strategy_seeds.sh writes: training seconds, the exact gap at 0.70 / 0.90 / 1.00, regret and
agreement by decision at 0.90, the sampled win rate's interval against the optimum's, and whether
the seed meets every target (gap at most 0.3 points at each skill, regret at most 0.01 pp,
agreement at least 99.5% at the net and 80% at the baseline, the optimum's win rate inside each
interval).

    studies/strategy_summary.py DIR [DIR ...]
    studies/strategy_summary.py --pair A[,A2...] B[,B2...]   # two recipes on the seeds both ran

--pair compares two recipes seed by seed (each side one folder or several, comma separated):
how many seeds each meets every target on, the seeds where only one does with the exact
two-sided sign test on them, and the mean exact gap at 0.90 of each with the mean paired
difference (95% Student-t intervals).
"""
import math
import re
import sys
from pathlib import Path

from study_kit import NAN, t_interval

SKILLS = ("0.70", "0.90", "1.00")


def cells(line):
    return [c.strip() for c in line.strip().strip("|").split("|")]


def agreement(kind):
    return "–" if kind[1] != kind[1] else f"{kind[1]:.1f}"


def seed_result(path):
    """One seed's numbers from its seed-S.txt, or None while it is unfinished."""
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
                elif c[0] in ("point-optimum", "oracle"):  # its name before the rename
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
    return {"seed": int(path.stem.removeprefix("seed-")),
            "training": training.group(1) if training else "?", "gaps": gaps,
            "regret": overall[0], "agreement": (serve, ret, baseline, net),
            "win": wins["0.90"], "inside": inside, "meets": meets}


def seed_row(path):
    r = seed_result(path)
    if r is None:
        return None
    gaps = " / ".join(f"{r['gaps'][s]:.2f}" for s in SKILLS)
    return (
        f"| {r['seed']} | {r['training']} s | {gaps} | {r['regret']:.3f} "
        f"| {' / '.join(agreement(kind) for kind in r['agreement'])} "
        f"| {r['win'][0]:.2f} ({r['win'][1]:.2f}–{r['win'][2]:.2f}) "
        f"| {'yes' if r['inside'] else 'no'} | {'yes' if r['meets'] else 'no'} |"
    )


def seed_files(directory):
    seeds = sorted(directory.glob("seed-*.txt"), key=lambda p: int(p.stem.split("-")[1]))
    if not seeds:
        sys.exit(f"error: {directory} holds no seed-S.txt")
    return seeds


def finished(folders):
    """Each finished seed's result over comma-separated folders (a later folder's wins)."""
    results = {}
    for directory in map(Path, folders.split(",")):
        for path in seed_files(directory):
            r = seed_result(path)
            if r is not None:
                results[r["seed"]] = r
    return results


def sign_test(wins, losses):
    """The exact two-sided binomial p-value of `wins` against `losses` at even odds."""
    n = wins + losses
    tail = sum(math.comb(n, k) for k in range(min(wins, losses) + 1)) / 2**n
    return min(1.0, 2 * tail) if n else 1.0


def pair(a_folders, b_folders):
    a, b = finished(a_folders), finished(b_folders)
    seeds = sorted(a.keys() & b.keys())
    if not seeds:
        sys.exit("error: the two sides share no finished seed")
    print(f"\nA = {a_folders}\nB = {b_folders}\n")
    print("| seed | A: gap pp 0.90 | A meets every target | B: gap pp 0.90 | B meets every target |")
    print("|---|---|---|---|---|")
    for s in seeds:
        print(f"| {s} | {a[s]['gaps']['0.90']:.2f} | {'yes' if a[s]['meets'] else 'no'} "
              f"| {b[s]['gaps']['0.90']:.2f} | {'yes' if b[s]['meets'] else 'no'} |")
    only_a = [s for s in seeds if a[s]["meets"] and not b[s]["meets"]]
    only_b = [s for s in seeds if b[s]["meets"] and not a[s]["meets"]]
    gap = {side: [r[s]["gaps"]["0.90"] for s in seeds] for side, r in (("A", a), ("B", b))}
    diff = [x - y for x, y in zip(gap["A"], gap["B"])]
    print(f"\n{len(seeds)} seeds: A meets every target on {sum(a[s]['meets'] for s in seeds)}, "
          f"B on {sum(b[s]['meets'] for s in seeds)}; only A on {len(only_a)} {only_a}, "
          f"only B on {len(only_b)} {only_b} (sign test p = {sign_test(len(only_a), len(only_b)):.3f})")
    for side in ("A", "B"):
        mean, half = t_interval(gap[side])
        print(f"mean exact gap at 0.90, {side}: {mean:.3f} ± {half:.3f} pp")
    mean, half = t_interval(diff)
    print(f"mean paired difference A - B: {mean:+.3f} ± {half:.3f} pp")


def main():
    if len(sys.argv) < 2:
        sys.exit("usage: studies/strategy_summary.py DIR [DIR ...] | --pair A B")
    if sys.argv[1] == "--pair":
        if len(sys.argv) != 4:
            sys.exit("usage: studies/strategy_summary.py --pair A[,A2...] B[,B2...]")
        return pair(sys.argv[2], sys.argv[3])
    for directory in map(Path, sys.argv[1:]):
        seeds = seed_files(directory)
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
