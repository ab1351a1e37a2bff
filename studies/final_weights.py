#!/usr/bin/env python3
"""Which of a run's networks would make the better final weights: its last checkpoints (from
match FROM on, every STEP matches) swept at skill 0.90 (100 matches, fatigue on, the sweeps'
evaluation seed) once with the playing network (`playing.safetensors`: the average in a run with
--average-over) and once with the online one (`online.safetensors`), each against the targets at
0.90: exact gap at most 0.3 points (shown both fatigues at 1), regret at most 0.01 pp, agreement
at least 80% at the baseline and 99.5% at the net. Prints one row per checkpoint and network and,
per run, how many of its checkpoints each network passes.

    studies/final_weights.py [--from M] [--step N] runs/RUN_A runs/RUN_B ...   (after `source launch/env.sh`)

Defaults: --from 52000 --step 200 (11 checkpoints of a 54,000-match run, the strategy preset's; about 2 s a sweep).
"""
import json
import pathlib
import sys

from study_kit import checkpoints, point_targets, sweep

NETWORKS = ("playing", "online")
FILES = {"playing": ("playing", "policy"), "online": ("online",)}


def main(argv: list[str]) -> None:
    start, step = 52000, 200
    while argv[:1] in (["--from"], ["--step"]):
        if argv[0] == "--from":
            start = int(argv[1])
        else:
            step = int(argv[1])
        argv = argv[2:]
    for run in map(pathlib.Path, argv):
        print(f"\n{run.name}\n\n| matches | network | exact gap pp (0.90) | regret pp | agreement % baseline / net | meets the targets at 0.90 |")
        print("|---|---|---|---|---|---|")
        passed = {network: [0, 0] for network in NETWORKS}
        for checkpoint in checkpoints(run):
            matches = json.loads((checkpoint / "checkpoint.json").read_text())["matches"]
            if matches < start or (matches - start) % step:
                continue
            for network in NETWORKS:
                # The playing network's file took its name on 2026-12-25 (policy.safetensors before).
                files = [checkpoint / f"{name}.safetensors" for name in FILES[network]]
                present = [f for f in files if f.is_file()]
                if not present:
                    continue
                gap, pp, baseline, net, ok = point_targets(sweep(present[0], matches=100))
                passed[network][0] += ok
                passed[network][1] += 1
                print(f"| {matches} | {network} | {max(gap, 0.0):.2f} | {pp:.4f} | {baseline:.1f} / {net:.1f} |"
                      f" {'yes' if ok else 'no'} |", flush=True)
        print()
        for network, (ok, total) in passed.items():
            print(f"{network}: meets the targets at 0.90 in {ok} of {total} checkpoints")


if __name__ == "__main__":
    main(sys.argv[1:])
