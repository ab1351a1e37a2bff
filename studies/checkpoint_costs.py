#!/usr/bin/env python3
"""What the checkpoints cost a run's learner, from its `logs/learner.log`: the checkpoints that
took the training state (Adam's moments and the replay buffer), the seconds from the checkpoint
before each to its log line (which follows its save), their sum less as many typical intervals,
and the longest; beside the typical interval of the others (their median).

    studies/checkpoint_costs.py runs/RUN_A runs/RUN_B ...
"""
import datetime
import pathlib
import statistics
import sys


def costs(run: pathlib.Path) -> str:
    times, with_state = [], []
    for line in (run / "logs" / "learner.log").read_text().splitlines():
        if "checkpoint matches=" in line:
            times.append(datetime.datetime.fromisoformat(line[:26]))
            with_state.append("training_state=true" in line)
    gaps = [(later - earlier).total_seconds() for earlier, later in zip(times, times[1:])]
    state = [gap for gap, took in zip(gaps, with_state[1:]) if took]
    typical = statistics.median(gap for gap, took in zip(gaps, with_state[1:]) if not took)
    extra = sum(state) - typical * len(state)
    return (f"| {run.name} | {len(state)} of {len(times)} | {sum(state):.1f} s | {extra:.1f} s | "
            f"{max(state):.2f} s | {typical:.3f} s | {(times[-1] - times[0]).total_seconds():.0f} s |")


if __name__ == "__main__":
    print("| run | checkpoints with the state | their intervals | beyond typical | longest | "
          "typical interval | first to last checkpoint |")
    print("|---|---|---|---|---|---|---|")
    for path in sys.argv[1:]:
        try:
            print(costs(pathlib.Path(path)))
        except (OSError, ValueError, statistics.StatisticsError) as error:
            sys.exit(f"checkpoint_costs.py: {path}: not a run with checkpoints ({error})")
