#!/usr/bin/env bash
# The paper's study in one command: the full paper run (Dueling Double DQN, paper curriculum) and
# the two ablations (--algo dqn; --curriculum fixed:0.50), two at a time on this machine's two
# cores, then each final checkpoint evaluated greedily beside the random and point-optimum baselines:
# 500 matches at skill 0.50, and the sweep up to 1.00. Writes runs/<prefix>-report.md.
#
#   studies/paper_study.sh [--seed S] [--matches N] [--eval-matches N] [--prefix NAME]
set -euo pipefail
cd "$(dirname "$0")/.."

seed=0
matches=1500
eval_matches=500
prefix=study
while [ $# -gt 0 ]; do
  case "$1" in
    --seed) seed="$2"; shift 2 ;;
    --matches) matches="$2"; shift 2 ;;
    --eval-matches) eval_matches="$2"; shift 2 ;;
    --prefix) prefix="$2"; shift 2 ;;
    -h|--help) sed -n '2,8p' "$0"; exit 0 ;;
    *) echo "unknown option $1" >&2; exit 2 ;;
  esac
done

source launch/env.sh
cargo build --release -p tennis-learner -p tennis-evaluator
learner=target/release/tennis-learner
evaluator=target/release/tennis-evaluator
runs=(
  "$prefix-ddqn-paper-seed$seed|--algo dueling-double --curriculum paper"
  "$prefix-dqn-paper-seed$seed|--algo dqn --curriculum paper"
  "$prefix-ddqn-fixed050-seed$seed|--algo dueling-double --curriculum fixed:0.50"
)

pids=()
stop_children() { for pid in "${pids[@]}"; do kill "$pid" 2>/dev/null || true; done; }
trap stop_children INT TERM

train() {
  local id="$1" args="$2"
  mkdir -p "runs/$id"
  local started=$SECONDS
  # shellcheck disable=SC2086
  "$learner" local --run-id "$id" --seed "$seed" --matches "$matches" $args > "runs/$id/learner.log" 2>&1
  echo $((SECONDS - started)) > "runs/$id/wall_seconds"
}

# Two runs at a time, one libtorch thread each: the third starts when either of the first ends.
for spec in "${runs[@]:0:2}"; do
  train "${spec%%|*}" "${spec#*|}" & pids+=($!)
done
wait -n
spec="${runs[2]}"; train "${spec%%|*}" "${spec#*|}" & pids+=($!)
wait

report="runs/$prefix-report.md"
{
  echo "# The paper's study (seed $seed, $matches training matches, $eval_matches evaluation matches per skill)"
  for spec in "${runs[@]}"; do
    id="${spec%%|*}"
    checkpoint=$(ls -d "runs/$id"/checkpoints/match-* | tail -n 1)
    echo
    echo "## $id (\`tennis-learner local ${spec#*|}\`)"
    echo
    curve=$("$evaluator" curve --train "runs/$id/train.jsonl")
    echo "Training wall time: $(cat "runs/$id/wall_seconds") s. Final checkpoint: \`$checkpoint\`. Curve: \`$curve\`."
    echo
    "$evaluator" sweep --checkpoint "$checkpoint" --baselines --skills 0.5 --matches "$eval_matches" --seed 1 \
      --threads 2 --json "runs/$id/eval-0.50.jsonl" 2>/dev/null
    "$evaluator" sweep --checkpoint "$checkpoint" --baselines --matches "$eval_matches" --seed 2 \
      --threads 2 --json "runs/$id/eval-sweep.jsonl" 2>/dev/null
  done
} > "$report"
echo "report: $report"
