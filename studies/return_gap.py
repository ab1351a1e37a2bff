#!/usr/bin/env python3
"""The return's near tie over a run: at every kept checkpoint of each run given, the online and
the playing network's value of the block minus the neutral return (`tennis-evaluator predict`,
returning at 0-0 of the second game, skill 0.90, both fatigues at 1), beside the fatigue-free
point model's point-win gap of the two (what the point optimum blocks by). Where the networks'
gap changes sign from checkpoint to checkpoint, the return a run ends with is a draw of that
noise (issue "Pacing a match", item 3).

    studies/return_gap.py [--every N] runs/RUN ...   (after `source launch/env.sh`)
"""
import json
import pathlib
import subprocess
import sys

from study_kit import EVALUATOR

SITUATION = ["--returning", "--games", "1-0", "--skill", "0.9", "--fatigue", "1",
             "--opponent-fatigue", "1", "--json"]


def values(network: pathlib.Path) -> dict[str, dict]:
    out = subprocess.run([EVALUATOR, "predict", "--checkpoint", str(network), *SITUATION],
                         check=True, capture_output=True, text=True).stdout
    return {a["action"]: a for a in json.loads(out)["actions"]}


def gap(network: pathlib.Path) -> float:
    v = values(network)
    return v["return_block"]["value"] - v["return_neutral"]["value"]


def main(argv: list[str]) -> None:
    every = 1000
    if argv[:1] == ["--every"]:
        every, argv = int(argv[1]), argv[2:]
    for run in map(pathlib.Path, argv):
        checkpoints = sorted((run / "checkpoints").glob("match-*"))
        first = values(checkpoints[-1] / "online.safetensors")
        exact = first["return_neutral"]["regret"] - first["return_block"]["regret"]
        print(f"\n{run.name}: the point model's point-win gap, block - neutral: {exact:+.5f}\n")
        print("| matches | online: block - neutral | playing: block - neutral |")
        print("|---|---|---|")
        flips, last = 0, None
        for checkpoint in checkpoints:
            matches = int(checkpoint.name.split("-")[1])
            if matches % every:
                continue
            playing = [checkpoint / f for f in ("playing.safetensors", "policy.safetensors")]
            playing = [p for p in playing if p.is_file()]
            online = gap(checkpoint / "online.safetensors")
            average = f"{gap(playing[0]):+.4f}" if playing else "-"
            print(f"| {matches} | {online:+.4f} | {average} |", flush=True)
            if last is not None and (online > 0) != (last > 0):
                flips += 1
            last = online
        print(f"\nthe online network's choice changed {flips} times between these checkpoints")


if __name__ == "__main__":
    main(sys.argv[1:])
