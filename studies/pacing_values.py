#!/usr/bin/env python3
"""What a network's values say about pacing, beside the game's (issue "Pacing a match", item 3):
at the first rally shot of the match (0-0, the agent serving, the agent at the baseline) for a
grid of both fatigues, the network's advantage of the lob and of the neutral rally over the
approach (its own units: Q-value differences) beside the game's (points of match-win, the game's
values: `tennis-evaluator predict` prices each action by them where `tennis-solve values` solved
them), and which shot each picks. Prints a markdown table.

    studies/pacing_values.py CHECKPOINT [--skill 0.9]
"""

import argparse
import json
import os
import subprocess
import sys

FATIGUES = (0.1, 0.3, 0.5, 0.7, 0.9)
SHORT = {"rally_aggressive": "AG", "rally_neutral": "NE", "approach_net": "AP", "defensive_lob": "LB"}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("checkpoint")
    parser.add_argument("--skill", type=float, default=0.9)
    args = parser.parse_args()
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    evaluator = os.path.join(root, os.environ.get("CARGO_TARGET_DIR", "target"), "release", "tennis-evaluator")
    situations = [
        {"rally": 1, "fatigue": agent, "opponent_fatigue": opponent, "skill": args.skill}
        for agent in FATIGUES for opponent in FATIGUES
    ]
    out = subprocess.run(
        [evaluator, "predict", "--checkpoint", args.checkpoint, "--stdin", "--json"],
        input="\n".join(json.dumps(s) for s in situations), capture_output=True, text=True, check=True,
    ).stdout
    print("| agent fatigue | opponent's | network: NE - AP, LB - AP (its units) | game: NE - AP, LB - AP (points of match-win) | network plays | the game's best |")
    print("|---|---|---|---|---|---|")
    agree = 0
    for situation, line in zip(situations, out.splitlines()):
        actions = {a["action"]: a for a in json.loads(line)["actions"]}
        if any("game" not in a for a in actions.values()):
            sys.exit("error: the game's values are not solved at this skill: tennis-solve values --skills S")
        net = {k: a["value"] for k, a in actions.items()}
        game = {k: a["game"]["match_win"] for k, a in actions.items()}
        plays = max(net, key=net.get)
        best = max(game, key=game.get)
        agree += plays == best
        print(
            f"| {situation['fatigue']:.1f} | {situation['opponent_fatigue']:.1f} "
            f"| {net['rally_neutral'] - net['approach_net']:+.4f}, {net['defensive_lob'] - net['approach_net']:+.4f} "
            f"| {100 * (game['rally_neutral'] - game['approach_net']):+.3f}, {100 * (game['defensive_lob'] - game['approach_net']):+.3f} "
            f"| {SHORT[plays]} | {SHORT[best]} |"
        )
    print(f"\nthe network plays the game's best shot in {agree} of {len(situations)} states")


if __name__ == "__main__":
    main()
