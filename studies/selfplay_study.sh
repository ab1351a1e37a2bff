#!/usr/bin/env bash
# Self-play toward the equilibrium (docs/results/opponents.md#self-play, docs/results/selfplay.md):
# for each training seed, the strategy preset at skill 0.5, fatigue off (the exact point game's
# model), a share of its matches (0.95) against a league of the run's own past snapshots and the
# rest against the four styles (`tennis-learner local ... --league SHARE --opponent-mix ...`, one
# update thread, --jobs runs at a time), then the exact standing of every checkpoint
# (`tennis-evaluator standing`: exploitability and match-win against each style, beside random
# play and the equilibrium). The league is the method's (selfplay.md's declared candidates):
#   league     a member every 2000 updates, the newest 16 kept (today's method)
#   current    a member every 100 updates, one kept: the opponent is the online network itself
#   league-explore, current-explore   the same, the members exploring (--league-epsilon 0.1)
# Writes OUT/NAME-seedS.txt as each finishes (OUT: docs/results/opponents; NAME: selfplay, or
# selfplay-NAME with --name, or the method's name with --method, -mN added for N matches other
# than 12000); flags after -- go to the learner.
#
#   studies/selfplay_study.sh [--matches N] [--seeds "1 2 3"] [--league SHARE] [--name NAME]
#                            [--method M] [--out DIR] [--jobs N] [-- LEARNER FLAGS]
#                            (default 12000 matches, league share 0.95, method league, 2 runs at a time)
set -euo pipefail
cd "$(dirname "$0")/.."
source launch/env.sh
matches=12000
seeds="1 2 3"
name=selfplay
league=0.95
method=league
out=docs/results/opponents
jobs=2
while [ $# -gt 0 ]; do
  case "$1" in
    --matches) matches="$2"; shift 2 ;;
    --seeds) seeds="$2"; shift 2 ;;
    --name) name="selfplay-$2"; shift 2 ;;
    --league) league="$2"; shift 2 ;;
    --method) method="$2"; name="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --jobs) jobs="$2"; shift 2 ;;
    --) shift; break ;;
    *) echo "unknown flag $1 (--matches N, --seeds \"S...\", --league SHARE, --name NAME, --method M, --out DIR, --jobs N, -- LEARNER FLAGS)" >&2; exit 2 ;;
  esac
done
case "$method" in
  league) members=(--league-every 2000 --league-size 16) ;;
  current) members=(--league-every 100 --league-size 1) ;;
  league-explore) members=(--league-every 2000 --league-size 16 --league-epsilon 0.1) ;;
  current-explore) members=(--league-every 100 --league-size 1 --league-epsilon 0.1) ;;
  *) echo "unknown method $method (league, current, league-explore, current-explore)" >&2; exit 2 ;;
esac
extra=("$@")
# A method's run of another length than the default is named by it too (league-m54000).
if [ "$name" = "$method" ] && [ "$matches" != 12000 ]; then name="$method-m$matches"; fi
cargo build --release --quiet -p tennis-learner -p tennis-evaluator --bins
mkdir -p "$out" runs/selfplay
one() {
  local seed=$1 run="$name-m$matches-seed$1"
  rm -rf "runs/selfplay/$run"
  target/release/tennis-learner local --preset strategy --seed "$seed" --curriculum fixed:0.5 \
    --no-fatigue --league "$league" --opponent-mix baseliner,net-rusher,counterpuncher,big-server \
    "${members[@]}" --threads 1 --matches "$matches" --checkpoint-every 1000 "${extra[@]}" \
    --runs-dir runs/selfplay --run-id "$run" > "runs/selfplay/$run.log" 2>&1
  {
    echo "# self-play seed $seed: runs/selfplay/$run (method $method, league share $league${extra[*]:+; learner flags: ${extra[*]}})"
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
  if [ "${#pids[@]}" -ge "$jobs" ]; then wait "${pids[0]}"; pids=("${pids[@]:1}"); fi
done
wait
