#!/usr/bin/env python3
"""The network's values against the exact ones, over training: at every checkpoint of each run
given, `tennis-evaluator predict --json` asked about the decision the optimum's net approach is
made of (a baseline rally shot, neutral ball, skill 0.90, both fatigues at 1) at three scores,
and its action gap, Q(approach_net) - Q(rally_neutral), set beside the exact gap. Rewards are
+1 / -1 a point, so an exact value is 2 p - 1 for point-win probability p; advantage learning
with alpha widens a gap between the best action and another to 1 / (1 - alpha) times the exact
one at its fixed point, so the column `exact x 1/(1-alpha)` is where a converged network sits.
Also the mean absolute error of the best action's value, max_a Q, against 2 max_a p - 1.

    studies/value_gaps.py RUN_DIR... [--alpha 0.9]   (after `source launch/env.sh`)
"""
import argparse
import json
import pathlib
import subprocess

from study_kit import checkpoints, EVALUATOR

# (what, predict flags): the baseline rally at three scores of a game.
SITUATIONS = [("0-0 serving", ["--serving", "--score", "0-0"]),
              ("30-40 serving", ["--serving", "--score", "30-40"]),
              ("40-30 returning", ["--returning", "--games", "1-0", "--score", "40-30"])]
COMMON = ["--rally", "2", "--skill", "0.9", "--fatigue", "1", "--opponent-fatigue", "1", "--json"]


def ask(checkpoint: pathlib.Path, flags: list[str]) -> dict[str, dict]:
    out = subprocess.run([EVALUATOR, "predict", "--checkpoint", str(checkpoint), *flags, *COMMON],
                         check=True, capture_output=True, text=True).stdout
    return {a["action"]: a for a in json.loads(out)["actions"]}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs="+")
    parser.add_argument("--alpha", type=float, default=0.9)
    args = parser.parse_args()
    widen = 1 / (1 - args.alpha)
    for run in map(pathlib.Path, args.runs):
        print(f"\n{run.name}\n")
        print("| matches | " + " | ".join(f"gap {name}" for name, _ in SITUATIONS)
              + " | best value error |")
        print("|---|" + "---|" * (len(SITUATIONS) + 1))
        exact_row = []
        for checkpoint in checkpoints(run):
            gaps, errors = [], []
            for _, flags in SITUATIONS:
                actions = ask(checkpoint, flags)
                net = actions["approach_net"]["value"] - actions["rally_neutral"]["value"]
                exact = 2 * (actions["approach_net"]["point_win"]
                             - actions["rally_neutral"]["point_win"])
                gaps.append(net)
                best = max(a["value"] for a in actions.values())
                errors.append(abs(best - (2 * max(a["point_win"] for a in actions.values()) - 1)))
                if len(exact_row) < len(SITUATIONS):
                    exact_row.append(exact)
            sidecar = json.loads((checkpoint / "checkpoint.json").read_text())
            print(f"| {sidecar['matches']} | " + " | ".join(f"{g:+.4f}" for g in gaps)
                  + f" | {sum(errors) / len(errors):.4f} |", flush=True)
        print("| exact | " + " | ".join(f"{e:+.4f}" for e in exact_row) + " | 0 |")
        print("| exact x 1/(1-alpha) | " + " | ".join(f"{e * widen:+.4f}" for e in exact_row)
              + " | |")


if __name__ == "__main__":
    main()
