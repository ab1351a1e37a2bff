#!/usr/bin/env bash
# Three seeds of the product measured against the game's optimum (issue "The optimum of the game
# as played", item 6): each trained by the main job (`launch/local.sh --preset strategy --seed S`,
# seeds 3901-3903, declared before their runs), its final checkpoint then played at 0.90, best of
# three, fatigue on, over 200,000 matches on the match seeds of the sampled check (seed 39001:
# the same matches the game's optimum and the point optimum played in
# docs/results/game-optimum/sample.jsonl), with its fatigue-free exact reading beside. Writes
# docs/results/game-optimum/product/seed-S.txt (the main job's summary and the sweep's tables) and
# seed-S.jsonl (the sweep's JSON line) as each seed finishes; the run's directory is deleted after
# (about 1.7 GB each). About 6 minutes a seed on an otherwise idle machine.
#   studies/game_optimum_product.sh            SEEDS="3901" studies/game_optimum_product.sh
set -euo pipefail
cd "$(dirname "$0")/.."
source launch/env.sh
out=docs/results/game-optimum/product
mkdir -p "$out"
for seed in ${SEEDS:-3901 3902 3903}; do
  run_id="game-optimum-product-seed$seed-$(date -u +%Y%m%dT%H%M%SZ)"
  launch/local.sh --preset strategy --seed "$seed" --run-id "$run_id" > "$out/seed-$seed.main.log" 2>&1
  checkpoint=$(ls -d runs/"$run_id"/checkpoints/match-* | sort -V | tail -1)
  {
    echo "# seed $seed: run $run_id, final checkpoint $checkpoint"
    grep -E "^training:|learner stopped" "$out/seed-$seed.main.log"
    target/release/tennis-evaluator sweep --checkpoint "$checkpoint" --skills 0.9 \
      --matches 200000 --seed 39001 --json "$out/seed-$seed.jsonl" 2> /dev/null
  } > "$out/seed-$seed.txt"
  rm -rf "runs/$run_id"
done
