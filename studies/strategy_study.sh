#!/usr/bin/env bash
# The strategy study (docs/results/journal/strategy.md): the replay-ratio x buffer grid, the recipe's
# ablations and the paper's settings at a low replay ratio, three training seeds per cell, every
# checkpoint scored by its exact regret and exact match-win; results go to
# docs/results/strategy/2026-12-15-study/ as each run ends, and a run already there is skipped.
#
#   studies/strategy_study.sh [--cells A,B] [--seeds 1,2,3] [--jobs 2]
#   studies/strategy_study.sh --summary        # the tables, from the results on disk
set -euo pipefail
cd "$(dirname "$0")/.."
source launch/env.sh
cargo build --release --workspace --bins
exec python3 studies/strategy_study.py "$@"
