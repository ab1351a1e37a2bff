#!/usr/bin/env bash
# The regret of each decision priced by the game's action values (issue "The optimum of the game
# as played", item 5): the point optimum, the game's optimum and the three product seeds kept by
# studies/game_value_product.sh (runs/game-value-product/seed-S), each swept at 0.90 (best of
# three, fatigue on, evaluation seed 9001) on 300 matches, every one read and priced
# (`tennis-evaluator sweep --read 300 --price 300`). Writes the sweeps' tables to
# docs/results/game-optimum/priced/POLICY.md and their JSON lines beside. Needs the cache's
# values and player at 0.90 (`tennis-solve values --skills 0.9`, `tennis-solve player --skills
# 0.9`). About 5 minutes a policy on two cores. MATCHES and THREADS (worker threads, one per core
# by default) may be set.
#   studies/game_regret.sh            POLICIES="point-optimum" THREADS=1 studies/game_regret.sh
set -euo pipefail
cd "$(dirname "$0")/.."
source launch/env.sh
cargo build --release -q -p tennis-evaluator
out=docs/results/game-optimum/priced
mkdir -p "$out"
matches=${MATCHES:-300}
for policy in ${POLICIES:-point-optimum optimum seed-3901 seed-3902 seed-3903}; do
  case $policy in
    seed-*) what=(--checkpoint "runs/game-value-product/$policy") ;;
    *) what=(--policy "$policy") ;;
  esac
  rm -f "$out/$policy.jsonl"
  started=$(date +%s)
  target/release/tennis-evaluator sweep "${what[@]}" --skills 0.9 --matches "$matches" \
    --read "$matches" --price "$matches" ${THREADS:+--threads "$THREADS"} \
    --json "$out/$policy.jsonl" > "$out/$policy.md.part" 2> /dev/null
  seconds=$(( $(date +%s) - started ))
  { cat "$out/$policy.md.part"; echo; echo "($seconds s, ${THREADS:-one per core} worker threads.)"; } > "$out/$policy.md"
  rm "$out/$policy.md.part"
done
