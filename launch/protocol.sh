#!/usr/bin/env bash
# A protocol's runs (docs/results/pacing-protocol.md): each declared recipe trained by the main
# job on each protocol seed (`launch/local.sh --preset RECIPE --seed S`), its final checkpoint
# judged against the protocol's targets (`tennis-evaluator judge`: it, the game's optimum and the
# point optimum on the same matches at each target's skill), the verdict appended to
# OUT/verdicts.jsonl with the recipe and the seed as labels and its training seconds, and the table
# (`judge --table`: per run, then per recipe with its Wilson interval) rewritten to OUT/table.md
# after each run. A run already in verdicts.jsonl is skipped, so the command resumes where it
# stopped; each run's directory is deleted once judged (its summary and the judge's tables stay
# in OUT/RECIPE-seed-S.md). First solves the game's optimum at each target's skill where the
# per-user cache lacks it (`tennis-solve player`, about 15 minutes a skill on two cores, once).
#
#   launch/protocol.sh --recipes pacing,strategy [--seeds 1000-1019] [--out DIR]
set -euo pipefail
cd "$(dirname "$0")/.."

recipes=""
seeds="1000-1019"
out=docs/results/pacing-protocol
while [ $# -gt 0 ]; do
  case "$1" in
    --recipes) recipes="$2"; shift 2 ;;
    --seeds) seeds="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    -h|--help) sed -n '2,13p' "$0"; exit 0 ;;
    *) echo "error: unknown option $1" >&2; exit 2 ;;
  esac
done
[ -n "$recipes" ] || { echo "error: --recipes R1,R2 (the protocol's declared recipes)" >&2; exit 2; }
[[ "$seeds" =~ ^([0-9]+)-([0-9]+)$ ]] || { echo "error: --seeds $seeds is not a range FIRST-LAST" >&2; exit 2; }
first=${BASH_REMATCH[1]}
last=${BASH_REMATCH[2]}
[ "$first" -le "$last" ] || { echo "error: --seeds $seeds: the first seed after the last" >&2; exit 2; }

source launch/env.sh
cargo build --release --workspace --bins
bin=target/release
mkdir -p "$out"
target/release/tennis-solve player --skills 0.7,0.9,1.0 --best-of 3
verdicts="$out/verdicts.jsonl"
touch "$verdicts"
IFS=, read -r -a recipe_list <<< "$recipes"
for seed in $(seq "$first" "$last"); do
  for recipe in "${recipe_list[@]}"; do
    if grep -q "\"recipe\":\"$recipe\",\"seed\":\"$seed\"" "$verdicts"; then continue; fi
    run_id="protocol-$recipe-seed$seed"
    rm -rf "runs/$run_id"
    summary="$out/$recipe-seed-$seed.md"
    launch/local.sh --preset "$recipe" --seed "$seed" --run-id "$run_id" > "$summary.log" 2>&1
    seconds=$(sed -n 's/^training: \([0-9]*\) s.*/\1/p' "$summary.log")
    checkpoint=$(ls -d "runs/$run_id"/checkpoints/match-* | sort -V | tail -1)
    {
      echo "# $recipe, seed $seed: run $run_id, final checkpoint $checkpoint"
      echo
      grep -E "^training:|learner stopped" "$summary.log"
      grep -ho "final weights: .*" "runs/$run_id/logs/learner.log" || true
      echo
      "$bin/tennis-evaluator" judge --checkpoint "$checkpoint" --label recipe="$recipe" \
        --label seed="$seed" --training-seconds "$seconds" --json "$verdicts"
    } > "$summary"
    rm -f "$summary.log"
    rm -rf "runs/$run_id"
    "$bin/tennis-evaluator" judge --table "$verdicts" > "$out/table.md"
    echo "$recipe seed $seed: $(tail -1 "$summary")"
  done
done
