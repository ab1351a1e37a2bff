#!/usr/bin/env bash
# The game's optimum (fatigue on) as a bracket at the three skills, refined over grids: builds the
# solver and appends one JSON line per solve to docs/results/game-optimum/bracket.jsonl (a line
# per skill, grid and rounding, with its time). On two cores: best of one at 0.05 and 0.025 takes
# about 18 minutes, best of three at 0.05 about 40, best of one at 0.0125 (skill 0.90) 8 more.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -q -p tennis-solve
out=docs/results/game-optimum/bracket.jsonl
solve=target/release/tennis-solve
$solve bracket --best-of 1 --spacings 0.05,0.025 --out "$out"
$solve bracket --best-of 3 --spacings 0.05 --out "$out"
$solve bracket --best-of 1 --spacings 0.0125 --skills 0.9 --out "$out"
