#!/usr/bin/env bash
# Self-play toward the equilibrium (docs/results/opponents.md#self-play): for each training seed,
# the strategy preset at skill 0.5, fatigue off (the exact point game's model), 95% of matches
# against a league of the run's own past snapshots (a member every 2000 updates, the newest 16
# kept) and 5% against the four styles (`tennis-learner local ... --league 0.95 --opponent-mix
# ...`, one core, two seeds at a time), then the exact standing of every checkpoint
# (`tennis-evaluator standing`: exploitability and match-win against each style, beside random
# play and the equilibrium). Writes docs/results/opponents/selfplay[-NAME]-seedS.txt as each
# finishes; flags after -- go to the learner (a variant, given a --name of its own).
#
#   studies/selfplay_study.sh [--matches N] [--seeds "1 2 3"] [--league SHARE] [--name NAME]
#                            [-- LEARNER FLAGS]          (default 12000 matches, league share 0.95)
set -euo pipefail
cd "$(dirname "$0")/.."
source launch/env.sh
matches=12000
seeds="1 2 3"
name=selfplay
league=0.95
while [ $# -gt 0 ]; do
  case "$1" in
    --matches) matches="$2"; shift 2 ;;
    --seeds) seeds="$2"; shift 2 ;;
    --name) name="selfplay-$2"; shift 2 ;;
    --league) league="$2"; shift 2 ;;
    --) shift; break ;;
    *) echo "unknown flag $1 (--matches N, --seeds \"S...\", --league SHARE, --name NAME, -- LEARNER FLAGS)" >&2; exit 2 ;;
  esac
done
extra=("$@")
cargo build --release --quiet -p tennis-learner -p tennis-evaluator --bins
out=docs/results/opponents
mkdir -p "$out" runs/selfplay
one() {
  local seed=$1 run="$name-m$matches-seed$1"
  rm -rf "runs/selfplay/$run"
  target/release/tennis-learner local --preset strategy --seed "$seed" --curriculum fixed:0.5 \
    --no-fatigue --league "$league" --opponent-mix baseliner,net-rusher,counterpuncher,big-server \
    --league-every 2000 --league-size 16 --matches "$matches" --checkpoint-every 1000 "${extra[@]}" \
    --runs-dir runs/selfplay --run-id "$run" > "runs/selfplay/$run.log" 2>&1
  {
    echo "# self-play seed $seed: runs/selfplay/$run (league share $league${extra[*]:+; learner flags: ${extra[*]}})"
    grep "training finished" "runs/selfplay/$run.log" | sed 's/.*INFO //'
    target/release/tennis-evaluator standing --skills 0.5 \
      --checkpoint $(ls -d "runs/selfplay/$run"/checkpoints/match-* | sort) 2> /dev/null
  } > "$out/$name-seed$seed.txt"
  echo "seed $seed done"
}
pids=()
for seed in $seeds; do
  one "$seed" &
  pids+=($!)
  if [ "${#pids[@]}" -ge 2 ]; then wait "${pids[0]}"; pids=("${pids[@]:1}"); fi
done
wait
