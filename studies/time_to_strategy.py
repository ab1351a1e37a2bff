#!/usr/bin/env python3
"""Time to strategy: every checkpoint of each run given (its wall-clock seconds and matches from
the sidecar) swept at skill 0.90 (400 matches, fatigue on, the sweeps' evaluation seed) for its exact
regret per decision and the exact match-win of its greedy choices (shown both fatigues at 1);
prints one table per run and the minutes until the regret falls below 0.02 and 0.01 pp.

    studies/time_to_strategy.py [--every N] runs/RUN_A runs/RUN_B ...   (after `source launch/env.sh`)

--every N takes only the checkpoints whose match count is a multiple of N (each sweep takes
about 20 s on one core).
"""
import json
import pathlib
import sys

from study_kit import checkpoints, sweep


def main(argv: list[str]) -> None:
    every = 1
    if argv[:1] == ["--every"]:
        every, argv = int(argv[1]), argv[2:]
    for run in map(pathlib.Path, argv):
        print(f"\n{run.name}\n\n| matches | minutes | regret pp (0.90) | exact match-win % | gap pp |")
        print("|---|---|---|---|---|")
        reached = {0.02: None, 0.01: None}
        for checkpoint in checkpoints(run):
            sidecar = json.loads((checkpoint / "checkpoint.json").read_text())
            if sidecar["matches"] % every:
                continue
            result = sweep(checkpoint)
            regret = 100 * result["regret"]["all"]["regret"]
            exact = result["policy_exact"]
            match_win = next(r["match_win"] for r in exact["readings"] if r["fatigue"] == 1.0)
            minutes = sidecar["wall_seconds"] / 60
            for threshold in reached:
                if reached[threshold] is None and regret < threshold:
                    reached[threshold] = minutes
            print(f"| {sidecar['matches']} | {minutes:.2f} | {regret:.4f} | {100 * match_win:.2f} |"
                  f" {100 * (exact['optimum_match_win'] - match_win):.2f} |", flush=True)
        for threshold, minutes in reached.items():
            when = "not reached" if minutes is None else f"{minutes:.2f} min"
            print(f"\nregret below {threshold} pp: {when}")


if __name__ == "__main__":
    main(sys.argv[1:])
