#!/usr/bin/env bash
# The search for the strategy recipe, one lever at a time: single-process runs of 600 matches at
# skill 0.90 (training seed 1), two at a time, each final checkpoint played greedily at 0.90 for
# 1000 matches (evaluation seed 101), beside the random policy and the optimum. This is the
# exploration behind the `strategy` preset (one training seed per variant: a screen, not the
# study); launch/strategy_study.sh measures the preset itself. Appends to runs/levers-sweeps.jsonl.
#
#   launch/strategy_levers.sh [--matches N]
set -euo pipefail
cd "$(dirname "$0")/.."

matches=600
while [ $# -gt 0 ]; do
  case "$1" in
    --matches) matches="$2"; shift 2 ;;
    -h|--help) sed -n '2,8p' "$0"; exit 0 ;;
    *) echo "unknown option $1" >&2; exit 2 ;;
  esac
done

source launch/env.sh
cargo build --release --workspace --bins
learner=target/release/tennis-learner
evaluator=target/release/tennis-evaluator
sweeps=runs/levers-sweeps.jsonl
# name|flags on top of --preset strategy
variants=(
  "lr5e-4|--lr 5e-4"
  "lr5e-4-al0|--lr 5e-4 --advantage-learning 0"
  "lr5e-4-al0.98|--lr 5e-4 --advantage-learning 0.98"
  "lr5e-4-scaled|--lr 5e-4 --scaled-inputs true"
  "lr1e-4|--lr 1e-4"
  "lr1e-4-al0.98|--lr 1e-4 --advantage-learning 0.98"
  "lr1e-4-batch1024|--lr 1e-4 --batch-size 1024"
  "lr5e-5|--lr 5e-5"
  "lr5e-5-hard2000|--lr 5e-5 --target-sync updates:2000"
  "lr5e-5-n3|--lr 5e-5 --n-step 3"
  "lr5e-5-n8-eps0.2|--lr 5e-5 --n-step 8 --epsilon-start 0.2 --epsilon-floor 0.2"
  "lr2e-5|--lr 2e-5"
  "lr2e-5-paper-reward|--lr 2e-5 --reward paper"
)

train() {
  local name="$1" flags="$2" id="levers-$1"
  [ -f "runs/$id/train.jsonl" ] && return 0
  # shellcheck disable=SC2086
  "$learner" local --preset strategy --seed 1 --matches "$matches" --run-id "$id" $flags \
    > "runs/$id.log" 2>&1
}
pids=()
trap 'for pid in "${pids[@]}"; do kill "$pid" 2> /dev/null || true; done' INT TERM
for spec in "${variants[@]}"; do
  train "${spec%%|*}" "${spec#*|}" &
  pids+=("$!")
  if [ "${#pids[@]}" -ge 2 ]; then wait "${pids[0]}"; pids=("${pids[@]:1}"); fi
done
for pid in "${pids[@]}"; do wait "$pid"; done

for spec in "${variants[@]}"; do
  id="levers-${spec%%|*}"
  checkpoint=$(ls -d "runs/$id"/checkpoints/match-* | tail -1)
  "$evaluator" sweep --checkpoint "$checkpoint" --skills 0.9 --matches 1000 --seed 101 \
    --json "$sweeps" > /dev/null
done
for policy in random oracle; do
  "$evaluator" sweep --policy "$policy" --skills 0.9 --matches 1000 --seed 101 --json "$sweeps" > /dev/null
done
echo "sweeps: $sweeps"
