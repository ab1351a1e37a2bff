#!/usr/bin/env python3
"""What an ensemble could buy, read off runs already trained: the final online networks of runs
from different seeds (other first weights, other data), swept as ensembles (the mean of their
Q-values: `tennis-evaluator sweep --checkpoint A B ...`) at skill 0.90 (100 matches, fatigue on,
the sweeps' evaluation seed) against the targets at 0.90 (exact gap at most 0.3 points, regret at most
0.01 pp, agreement at least 80% at the baseline and 99.5% at the net): each run alone, every pair,
and a sample of triples (drawn with a fixed seed). Prints one row per ensemble and the share
that meets the targets at each size.

    studies/ensemble_of_runs.py [--triples N] runs/RUN_A runs/RUN_B ...   (after `source launch/env.sh`)

Default: --triples 120 (about 3 s a sweep).
"""
import itertools
import pathlib
import random
import sys

from study_kit import checkpoints, point_targets, sweep


def main(argv: list[str]) -> None:
    triples = 120
    if argv[:1] == ["--triples"]:
        triples, argv = int(argv[1]), argv[2:]
    runs = [pathlib.Path(run) for run in argv]
    finals = [checkpoints(run)[-1] / "online.safetensors" for run in runs]
    names = [run.name for run in runs]
    sample = list(itertools.combinations(range(len(runs)), 3))
    random.Random(5).shuffle(sample)
    groups = [(i,) for i in range(len(runs))] + list(itertools.combinations(range(len(runs)), 2))
    groups += sorted(sample[:triples])
    print("| networks | exact gap pp (0.90) | regret pp | agreement % baseline / net | meets the targets at 0.90 |")
    print("|---|---|---|---|---|")
    passed: dict[int, list[int]] = {}
    for group in groups:
        gap, pp, baseline, net, ok = point_targets(sweep([finals[i] for i in group], matches=100))
        tally = passed.setdefault(len(group), [0, 0])
        tally[0] += ok
        tally[1] += 1
        print(f"| {' + '.join(names[i] for i in group)} | {max(gap, 0.0):.2f} | {pp:.4f} |"
              f" {baseline:.1f} / {net:.1f} | {'yes' if ok else 'no'} |", flush=True)
    print()
    for size, (ok, total) in sorted(passed.items()):
        print(f"ensembles of {size}: {ok} of {total} meet the targets at 0.90")


if __name__ == "__main__":
    main(sys.argv[1:])
