#!/usr/bin/env bash
# The figures of docs/results/: each run's final checkpoint swept greedily beside the random policy
# and the optimum (the paper's nine skills, fatigue on, the sweeps' evaluation seed), drawn with its
# training logs by `tennis-evaluator figures`; and a screenshot of the first run's report page
# (headless Chromium).
#
#   launch/figures.sh --name NAME --reward paper|points [--matches N] RUN_DIR...
#
# Writes docs/results/figures/NAME/ (sweep.jsonl, *.svg, *.png) and, with --screenshot FILE, the
# top of RUN_DIR/report.html as FILE.
set -euo pipefail
cd "$(dirname "$0")/.."

matches=2000
name=""
reward=""
screenshot=""
runs=()
while [ $# -gt 0 ]; do
  case "$1" in
    --name) name="$2"; shift 2 ;;
    --reward) reward="$2"; shift 2 ;;
    --matches) matches="$2"; shift 2 ;;
    --screenshot) screenshot="$2"; shift 2 ;;
    -h|--help) sed -n '2,10p' "$0"; exit 0 ;;
    -*) echo "unknown option $1" >&2; exit 2 ;;
    *) runs+=("$1"); shift ;;
  esac
done
if [ -z "$name" ] || [ -z "$reward" ] || [ ${#runs[@]} -eq 0 ]; then
  echo "give --name, --reward and at least one run directory" >&2
  exit 2
fi

source launch/env.sh
cargo build --release -p tennis-evaluator
evaluator=target/release/tennis-evaluator
out="docs/results/figures/$name"
mkdir -p "$out"
sweep="$out/sweep.jsonl"
: > "$sweep"
train=()
for run in "${runs[@]}"; do
  checkpoint="$run/checkpoints/$(ls "$run/checkpoints" | sort -V | tail -1)"
  "$evaluator" sweep --checkpoint "$checkpoint" --matches "$matches" \
    --reward "$reward" --json "$sweep" > /dev/null
  train+=("$run/train.jsonl")
done
"$evaluator" sweep --policy random --baselines --matches "$matches" \
  --reward "$reward" --json "$sweep" > /dev/null
"$evaluator" figures --sweep "$sweep" --train "${train[@]}" --out "$out"

if [ -n "$screenshot" ]; then
  page="${runs[0]}/report.html"
  [ -f "$page" ] || "$evaluator" report "${runs[0]}"
  chromium --headless --no-sandbox --disable-gpu --hide-scrollbars --force-device-scale-factor=1 \
    --window-size=1400,2400 --screenshot="$screenshot" "file://$PWD/$page" 2> /dev/null
  echo "$screenshot"
fi
