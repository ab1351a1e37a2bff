#!/usr/bin/env bash
# The game's optimum (fatigue on) as a bracket at the three skills, refined over grids, and the
# point optimum's play valued in the same game: builds the solver and appends one JSON line per
# solve to docs/results/game-optimum/bracket.jsonl (policy, skill, grid, rounding, match-win,
# time, the premise checked); `studies/game_optimum_summary.py` makes the tables. On two cores,
# best of one: about 40 s a solve at a spacing of 0.05, 75 s at 0.025, 5-6 min at 0.005 (the
# point optimum's valuation about a third of that); best of three about six times as long.
#   studies/game_optimum.sh [--phase 1|2|3|4|5|6|7|8]   # one phase; all eight by default (about 5 h)
# 1: best of one at 0.05 and 0.025, three skills; 2: best of one at 0.005, three skills;
# 3: best of three at 0.025, skill 0.90, the estimate of both plays; 4: the point optimum's
# play at best of one, 0.005, three skills. 5 and 6, the sampled check (`tennis-solve sample`,
# to docs/results/game-optimum/sample.jsonl): the optimum as a player beside the point optimum,
# 2 M matches each on the same seeds; 5: best of one at 0.005, three skills (about 17 min a
# skill); 6: best of three at 0.025, skill 0.90, the player kept in the per-user cache for
# `--policy optimum` (about 30 min). 7: the bracket at best of three, the lower and the upper
# bounds: a spacing of 0.1 at three skills (about 30 min), then 0.05 at 0.90 (over 40 min).
# 8: the sampled check at best of three at the other two skills, 0.70 and 1.00 (as phase 6: the
# player kept in the cache, then 2 M matches each; about 25 min a skill).
set -euo pipefail
cd "$(dirname "$0")/.."
case "${1:-}" in
    "") phase=all ;;
    --phase) phase=${2:?"--phase needs 1 to 8"} ;;
    *) echo "usage: $0 [--phase 1|2|3|4|5|6|7|8]" >&2; exit 2 ;;
esac
cargo build --release -q -p tennis-solve
out=docs/results/game-optimum/bracket.jsonl
solve=target/release/tennis-solve
if [[ $phase == all || $phase == 1 ]]; then
    $solve bracket --best-of 1 --spacings 0.05,0.025 --out "$out"
fi
if [[ $phase == all || $phase == 2 ]]; then
    $solve bracket --best-of 1 --spacings 0.005 --skills 0.9,0.7,1.0 --out "$out"
fi
if [[ $phase == all || $phase == 3 ]]; then
    for policy in optimum point-optimum; do
        $solve bracket --best-of 3 --spacings 0.025 --skills 0.9 --roundings interpolate \
            --policy $policy --out "$out"
    done
fi
if [[ $phase == all || $phase == 4 ]]; then
    $solve bracket --best-of 1 --spacings 0.005 --skills 0.9,0.7,1.0 --policy point-optimum --out "$out"
fi
sampled=docs/results/game-optimum/sample.jsonl
if [[ $phase == all || $phase == 5 ]]; then
    $solve sample --best-of 1 --spacing 0.005 --skills 0.9,0.7,1.0 --out "$sampled"
fi
if [[ $phase == all || $phase == 6 ]]; then
    # The player is kept in the per-user cache (where `--policy optimum` reads it), then played.
    $solve player --best-of 3 --skills 0.9
    $solve sample --best-of 3 --spacing 0.025 --skills 0.9 --out "$sampled"
fi
if [[ $phase == all || $phase == 7 ]]; then
    $solve bracket --best-of 3 --spacings 0.1 --roundings down,up --out "$out"
    $solve bracket --best-of 3 --spacings 0.05 --skills 0.9 --roundings down,up --out "$out"
fi
if [[ $phase == all || $phase == 8 ]]; then
    $solve player --best-of 3 --skills 0.7,1.0
    $solve sample --best-of 3 --spacing 0.025 --skills 0.7,1.0 --out "$sampled"
fi
