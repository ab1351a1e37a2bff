#!/usr/bin/env bash
# The game's optimum (fatigue on) as a bracket at the three skills, refined over grids: builds the
# solver and appends one JSON line per solve to docs/results/game-optimum/bracket.jsonl (a line
# per skill, grid and rounding, with its time). On two cores, best of one: about 40 s a solve at
# a spacing of 0.05, 75 s at 0.025, 6-7 min at 0.005; best of three about six times as long.
# `--phase N` runs one phase (1: best of one at 0.05 and 0.025; 2: best of one at 0.005; 3: best
# of three at 0.05, skill 0.90); all three by default (about 95 minutes).
set -euo pipefail
cd "$(dirname "$0")/.."
phase=${2:-all}
[[ "${1:-}" == "--phase" || -z "${1:-}" ]] || { echo "usage: $0 [--phase 1|2|3]" >&2; exit 2; }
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
    $solve bracket --best-of 3 --spacings 0.05 --skills 0.9 --out "$out"
fi
