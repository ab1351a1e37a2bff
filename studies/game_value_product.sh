#!/usr/bin/env bash
# Three seeds of the product read in the game as played (issue "The optimum of the game as
# played", items 4 and 6): each trained by the main job (`launch/local.sh --preset strategy
# --seed S`, seeds 3901-3903, declared for item 6 before their first runs), its final checkpoint
# judged by the pacing protocol's second version (`tennis-evaluator judge --targets pacing-2`:
# 4,000 matches at 0.70, 0.90 and 1.00, best of three, fatigue on, evaluation seed 5151, each read
# by the game's values as a control variate beside the game's optimum and the point optimum on
# the same matches), the
# seconds the judging took, and a 1,000-match sweep at the same skills for the fatigue-free exact
# reading beside. Writes docs/results/game-optimum/read/seed-S.md as each seed finishes and
# appends its verdict to docs/results/game-optimum/read/verdicts.jsonl; the run's directory is
# deleted after, its final checkpoint kept in runs/game-value-product/seed-S. Needs the cache's
# players and values (`tennis-solve player --skills 0.7,0.9,1.0`, `tennis-solve values --skills
# 0.7,0.9,1.0`). About 8 minutes a seed on an otherwise idle machine.
#   studies/game_value_product.sh            SEEDS="3901" studies/game_value_product.sh
set -euo pipefail
cd "$(dirname "$0")/.."
source launch/env.sh
out=docs/results/game-optimum/read
mkdir -p "$out" runs/game-value-product
for seed in ${SEEDS:-3901 3902 3903}; do
  run_id="game-value-product-seed$seed"
  rm -rf "runs/$run_id"
  log="runs/$run_id.log"
  launch/local.sh --preset strategy --seed "$seed" --run-id "$run_id" > "$log" 2>&1
  checkpoint=$(ls -d "runs/$run_id"/checkpoints/match-* | sort -V | tail -1)
  kept="runs/game-value-product/seed-$seed"
  rm -rf "$kept" && cp -r "$checkpoint" "$kept"
  {
    echo "# Seed $seed: the strategy preset's final checkpoint ($(basename "$checkpoint")) read in the game as played"
    echo
    grep -E "^training:" "$log"
    grep -ho "final weights: .*" "runs/$run_id/logs/learner.log" || true
    echo
    start=$(date +%s.%N)
    target/release/tennis-evaluator judge --targets pacing-2 --checkpoint "$kept" --seed 5151 \
      --label seed="$seed" --label recipe=strategy --json "$out/verdicts.jsonl"
    echo
    echo "judged in $(echo "$(date +%s.%N) - $start" | bc) s on $(nproc) cores"
    echo
    echo '```'
    target/release/tennis-evaluator sweep --checkpoint "$kept" --skills 0.7,0.9,1.0 --matches 1000 2> /dev/null
    echo '```'
  } > "$out/seed-$seed.md"
  rm -rf "runs/$run_id" "$log"
done
