#!/usr/bin/env bash
# The baseline study: the random policy and the point optimum (the exact win-maximising policy
# of the fatigue-free point model) over the paper's skill sweep and beyond, with fatigue on (the
# paper's model) and off (the exactly solvable model), into
# runs/<run-id>/.
#
#   studies/baselines.sh [--matches N] [--run-id ID] [--quick]
set -euo pipefail
cd "$(dirname "$0")/.."

matches=20000
run_id="baselines-$(date -u +%Y%m%dT%H%M%SZ)"
while [ $# -gt 0 ]; do
  case "$1" in
    --matches) matches="$2"; shift 2 ;;
    --run-id) run_id="$2"; shift 2 ;;
    --quick) matches=200; shift ;;
    -h|--help) sed -n '2,7p' "$0"; exit 0 ;;
    *) echo "unknown option $1" >&2; exit 2 ;;
  esac
done

source launch/env.sh
cargo build --release -p tennis-evaluator
run_dir="runs/$run_id"
mkdir -p "$run_dir"
evaluator=target/release/tennis-evaluator
report="$run_dir/baselines.md"
: > "$report"
for fatigue in on off; do
  flag=""; [ "$fatigue" = off ] && flag="--no-fatigue"
  for policy in random point-optimum; do
    echo "== $policy, fatigue $fatigue, $matches matches per skill" | tee -a "$report"
    # Two worker threads: this machine's two cores.
    "$evaluator" sweep --policy "$policy" --matches "$matches" --threads 2 --seed 0 $flag \
      --json "$run_dir/baselines.jsonl" | tee -a "$report"
  done
done
echo
echo "results: $report (tables) and $run_dir/baselines.jsonl (one JSON line per policy and skill)"
