#!/usr/bin/env bash
# Self-play toward the equilibrium (docs/results/selfplay.md, docs/results/opponents.md#self-play):
# for each training seed, one run of the main job (`launch/local.sh`: the learner, two actors and
# the evaluator over Zenoh) of the strategy preset at skill 0.5, fatigue off (the exact point
# game's model), a share of its matches (0.95) against a league of the run's own past networks and
# the rest against the four styles; the evaluator logs the exact exploitability of a snapshot
# about every checkpoint (eval.jsonl, TensorBoard, report.html), and after the run every
# checkpoint's exact standing (`tennis-evaluator standing`: exploitability and match-win against
# each style, beside random play and the equilibrium) goes to OUT/NAME-seedS.txt. The league is
# the method's (selfplay.md's declared candidates):
#   league     a member every 2000 updates, the newest 16 kept (the method before)
#   current    a member every 100 updates, one kept: the opponent is the online network itself
#   league-explore, current-explore   the same, the members exploring (--league-epsilon 0.1)
# OUT: docs/results/opponents; NAME: selfplay, selfplay-NAME with --name, or the method's name
# with --method (-mN added for N matches other than 12000). Flags after -- go to the learner.
#
#   studies/selfplay_study.sh [--matches N] [--seeds "1 2 3"] [--league SHARE] [--name NAME]
#                            [--method M] [--out DIR] [--port P] [-- LEARNER FLAGS]
#                            (default 12000 matches, league share 0.95, method league, port 7460)
set -euo pipefail
cd "$(dirname "$0")/.."
source launch/env.sh
matches=12000
seeds="1 2 3"
name=selfplay
league=0.95
method=league
out=docs/results/opponents
port=7460
while [ $# -gt 0 ]; do
  case "$1" in
    --matches) matches="$2"; shift 2 ;;
    --seeds) seeds="$2"; shift 2 ;;
    --name) name="selfplay-$2"; shift 2 ;;
    --league) league="$2"; shift 2 ;;
    --method) method="$2"; name="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --port) port="$2"; shift 2 ;;
    --) shift; break ;;
    *) echo "unknown flag $1 (--matches N, --seeds \"S...\", --league SHARE, --name NAME, --method M, --out DIR, --port P, -- LEARNER FLAGS)" >&2; exit 2 ;;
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
if [ "$name" = "$method" ] && [ "$matches" != 12000 ]; then name="$method-m$matches"; fi
mkdir -p "$out"
for seed in $seeds; do
  run="$name-seed$seed"; [[ $name == selfplay* ]] || run="selfplay-$run"
  rm -rf "runs/$run"
  # A sweep about every checkpoint: a match is about 2.3 updates with the preset's rate.
  launch/local.sh --preset strategy --seed "$seed" --run-id "$run" --port "$port" \
    --sweep-every 2300 --sweep-skills 0.5 -- --curriculum fixed:0.5 --no-fatigue \
    --league "$league" --opponent-mix baseliner,net-rusher,counterpuncher,big-server \
    "${members[@]}" --matches "$matches" --checkpoint-every 1000 "${extra[@]}" \
    > "runs/$run.log" 2>&1
  {
    echo "# self-play seed $seed: runs/$run (method $method, league share $league${extra[*]:+; learner flags: ${extra[*]}})"
    grep "^training:" "runs/$run.log"
    target/release/tennis-evaluator standing --skills 0.5 \
      --checkpoint $(ls -d "runs/$run"/checkpoints/match-* | sort -V) 2> /dev/null
  } > "$out/$name-seed$seed.txt"
  echo "seed $seed done"
done
