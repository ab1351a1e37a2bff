#!/usr/bin/env bash
# The strategy preset as the product: three training seeds, each trained by the main job
# (`launch/local.sh --preset strategy --seed S`: the distributed system on two cores), then its
# final weights swept with the baselines at 0.70, 0.90 and 1.00 (4000 matches per skill, fatigue
# on, the sweeps' evaluation seed, unlike any training seed), with the exact match-win of its greedy
# choices. Writes docs/results/strategy/DATE-product/seed-S.txt, DATE the day it starts (the main
# job's summary and the sweep's tables), as each seed finishes. Run it on an otherwise idle machine: about 20 minutes.
#
#   studies/strategy_seeds.sh [-- LEARNER FLAGS]   # flags on top of the preset, passed to local.sh
#   OUT=DIR SEEDS="1 2" studies/strategy_seeds.sh   # another results folder, other seeds
set -euo pipefail
cd "$(dirname "$0")/.."
source launch/env.sh
out=${OUT:-docs/results/strategy/$(date -u +%F)-product}
[ "${1:-}" = "--" ] && shift
mkdir -p "$out"
for seed in ${SEEDS:-1 2 3}; do
  run_id="product-strategy-seed$seed-$(date -u +%Y%m%dT%H%M%SZ)"
  launch/local.sh --preset strategy --seed "$seed" --run-id "$run_id" -- "$@" \
    > "$out/seed-$seed.main.log" 2>&1
  checkpoint=$(ls -d runs/"$run_id"/checkpoints/match-* | sort -V | tail -1)
  {
    echo "# seed $seed: run $run_id, final checkpoint $checkpoint"
    grep -E "^training:|learner stopped" "$out/seed-$seed.main.log"
    target/release/tennis-evaluator sweep --checkpoint "$checkpoint" --baselines \
      --skills 0.7,0.9,1.0 --matches 4000 2> /dev/null
  } > "$out/seed-$seed.txt"
done
