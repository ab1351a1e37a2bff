#!/usr/bin/env bash
# The strategy study: the `strategy` preset trained with three seeds by the distributed system
# (launch/local.sh, two cores, one run at a time) and by the single process (tennis-learner local,
# two at a time), every final checkpoint played greedily with fatigue on, 4000 matches per skill,
# with evaluation seeds unlike the training seeds, beside the random policy and the optimum.
# Appends sweep lines to runs/<prefix>-sweeps.jsonl and writes runs/<prefix>-summary.md.
#
#   launch/strategy_study.sh [--seeds "1 2 3"] [--eval-matches N] [--prefix NAME]
#                            [--only distributed|local|evaluate]
set -euo pipefail
cd "$(dirname "$0")/.."

seeds="1 2 3"
eval_matches=4000
prefix=strategy
only=""
while [ $# -gt 0 ]; do
  case "$1" in
    --seeds) seeds="$2"; shift 2 ;;
    --eval-matches) eval_matches="$2"; shift 2 ;;
    --prefix) prefix="$2"; shift 2 ;;
    --only) only="$2"; shift 2 ;;
    -h|--help) sed -n '2,9p' "$0"; exit 0 ;;
    *) echo "unknown option $1" >&2; exit 2 ;;
  esac
done

source launch/env.sh
cargo build --release --workspace --bins
learner=target/release/tennis-learner
evaluator=target/release/tennis-evaluator
sweeps="runs/$prefix-sweeps.jsonl"
skills=0.7,0.9,1.0

if [ -z "$only" ] || [ "$only" = distributed ]; then
  for seed in $seeds; do
    id="$prefix-distributed-seed$seed"
    [ -d "runs/$id" ] && { echo "runs/$id exists: skipped"; continue; }
    started=$SECONDS
    launch/local.sh --preset strategy --seed "$seed" --run-id "$id" | tee "runs/$id.out"
    echo $((SECONDS - started)) > "runs/$id/wall_seconds"
  done
fi

local_run() {
  local seed="$1" id="$prefix-local-seed$1"
  mkdir -p "runs/$id"
  local started=$SECONDS
  "$learner" local --preset strategy --seed "$seed" --run-id "$id" > "runs/$id/learner.log" 2>&1
  echo $((SECONDS - started)) > "runs/$id/wall_seconds"
}
if [ -z "$only" ] || [ "$only" = local ]; then
  pids=()
  trap 'for pid in "${pids[@]}"; do kill "$pid" 2> /dev/null || true; done' INT TERM
  for seed in $seeds; do
    [ -f "runs/$prefix-local-seed$seed/train.jsonl" ] && { echo "local seed $seed exists: skipped"; continue; }
    local_run "$seed" &
    pids+=("$!")
    # Two single-process runs at a time, one per core.
    if [ "${#pids[@]}" -ge 2 ]; then wait "${pids[0]}"; pids=("${pids[@]:1}"); fi
  done
  for pid in "${pids[@]}"; do wait "$pid"; done
fi

if [ -z "$only" ] || [ "$only" = evaluate ]; then
  for seed in $seeds; do
    # Evaluation seeds 9000 + training seed: unlike any training seed.
    eval_seed=$((9000 + seed))
    for mode in distributed local; do
      checkpoint=$(ls -d "runs/$prefix-$mode-seed$seed"/checkpoints/match-* 2> /dev/null | tail -1)
      [ -n "$checkpoint" ] || { echo "no checkpoint for $mode seed $seed"; continue; }
      "$evaluator" sweep --checkpoint "$checkpoint" --skills "$skills" --matches "$eval_matches" \
        --seed "$eval_seed" --json "$sweeps" > /dev/null
    done
    for policy in random oracle; do
      "$evaluator" sweep --policy "$policy" --skills "$skills" --matches "$eval_matches" \
        --seed "$eval_seed" --json "$sweeps" > /dev/null
    done
  done
  python3 launch/strategy_summary.py "$sweeps" "$prefix" runs > "runs/$prefix-summary.md"
  echo "summary: runs/$prefix-summary.md"
fi
