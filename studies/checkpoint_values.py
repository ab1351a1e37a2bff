#!/usr/bin/env python3
"""Two actions' value gap over a run: at every kept checkpoint of each run given, the online and
the playing network's value of one action minus another's in one situation (`tennis-evaluator
predict`, skill 0.90, both fatigues at 1), beside the fatigue-free point model's point-win gap of
the two. Where the networks' gap changes sign from checkpoint to checkpoint, the choice a run
ends with is a draw of that noise; where it grows far past the model's, a value runs away (issue
"Pacing a match", item 3).

    studies/checkpoint_values.py [--at return|rally] [--every N] runs/RUN ...
        (after `source launch/env.sh`)

--at return (the default): the block minus the neutral return, returning at 0-0 of the second
game. --at rally: the defensive lob minus the neutral rally shot at the match's first rally shot.
"""
import json
import pathlib
import subprocess
import sys

from study_kit import checkpoints, EVALUATOR

FATIGUES = ["--skill", "0.9", "--fatigue", "1", "--opponent-fatigue", "1", "--json"]
SITUATIONS = {
    "return": (["--returning", "--games", "1-0"], "return_block", "return_neutral", "block - neutral"),
    "rally": (["--rally", "1"], "defensive_lob", "rally_neutral", "lob - neutral"),
}


def values(network: pathlib.Path, situation: list[str]) -> dict[str, dict]:
    out = subprocess.run([EVALUATOR, "predict", "--checkpoint", str(network), *situation, *FATIGUES],
                         check=True, capture_output=True, text=True).stdout
    return {a["action"]: a for a in json.loads(out)["actions"]}


def main(argv: list[str]) -> None:
    every, at = 1000, "return"
    while argv[:1] in (["--every"], ["--at"]):
        if argv[0] == "--every":
            every = int(argv[1])
        else:
            at = argv[1]
        argv = argv[2:]
    if at not in SITUATIONS:
        sys.exit(f"error: --at {at}: one of {', '.join(SITUATIONS)}")
    situation, first, second, label = SITUATIONS[at]

    def gap(network: pathlib.Path) -> float:
        v = values(network, situation)
        return v[first]["value"] - v[second]["value"]

    for run in map(pathlib.Path, argv):
        kept = checkpoints(run)
        if not kept:
            sys.exit(f"error: {run} has no checkpoints (a run directory: runs/RUN)")
        last = values(kept[-1] / "online.safetensors", situation)
        exact = last[second]["regret"] - last[first]["regret"]
        print(f"\n{run.name}: the point model's point-win gap, {label}: {exact:+.5f}\n")
        print(f"| matches | online: {label} | playing: {label} |")
        print("|---|---|---|")
        flips, previous = 0, None
        for checkpoint in kept:
            matches = int(checkpoint.name.split("-")[1])
            if matches % every:
                continue
            playing = [checkpoint / f for f in ("playing.safetensors", "policy.safetensors")]
            playing = [p for p in playing if p.is_file()]
            online = gap(checkpoint / "online.safetensors")
            average = f"{gap(playing[0]):+.4f}" if playing else "-"
            print(f"| {matches} | {online:+.4f} | {average} |", flush=True)
            if previous is not None and (online > 0) != (previous > 0):
                flips += 1
            previous = online
        print(f"\nthe online network's choice changed {flips} times between these checkpoints")


if __name__ == "__main__":
    main(sys.argv[1:])
