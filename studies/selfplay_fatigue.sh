#!/usr/bin/env bash
# Self-play with fatigue on, measured without exact tools (docs/results/selfplay.md, "Fatigue"):
# learned best responses (the strategy preset trained against a frozen checkpoint, `tennis-learner
# local --opponent-checkpoint C`, 54,000 matches, one update thread, two runs at a time), each
# sampled against the checkpoint it answers beside the checkpoint against itself
# (studies/selfplay_fatigue.py, 4,000 matches on seeds 4240 on):
#   calibration  fatigue off, against a checkpoint whose exact exploitability is 1.15 points
#   fatigue-free the judged league-m54000 seed 4201 (0.05 points exactly, fatigue off), with fatigue on
#   fatigue-on   a self-play run of the chosen method with fatigue on (seed 4211), with fatigue on
# Writes docs/results/selfplay/fatigue/NAME.txt; needs the judged runs and the Python package.
#
#   studies/selfplay_fatigue.sh
set -euo pipefail
cd "$(dirname "$0")/.."
source launch/env.sh
out=docs/results/selfplay/fatigue
venv="${XDG_CACHE_HOME:-$HOME/.cache}/tennis-rl/opponents-venv"
[ -x "$venv/bin/python" ] || python3 -m venv "$venv"
"$venv/bin/pip" install --quiet ./python
mkdir -p "$out" runs/selfplay-fatigue
learner() { target/release/tennis-learner local --preset strategy --curriculum fixed:0.5 --matches 54000 \
  --threads 1 --runs-dir runs/selfplay-fatigue "$@"; }
last() { echo "runs/selfplay-fatigue/$1/checkpoints/match-54000"; }
blocking=runs/selfplay-league-seed4202/checkpoints/match-12000
free=runs/selfplay-league-m54000-seed4201/checkpoints/match-54000
learner --seed 4211 --league 0.95 --opponent-mix baseliner,net-rusher,counterpuncher,big-server \
  --league-every 2000 --league-size 16 --run-id selfplay-fatigue-on-seed4211 > runs/selfplay-fatigue/a.log 2>&1 &
a=$!
learner --seed 4223 --no-fatigue --opponent-checkpoint "$blocking" --run-id reply-calibration > runs/selfplay-fatigue/c.log 2>&1
learner --seed 4221 --opponent-checkpoint "$free" --run-id reply-fatigue-free > runs/selfplay-fatigue/b.log 2>&1
wait "$a"
learner --seed 4222 --opponent-checkpoint "$(last selfplay-fatigue-on-seed4211)" --run-id reply-fatigue-on > runs/selfplay-fatigue/d.log 2>&1
# The three samples side by side (about 37 ms a match in one process).
sample() { OPENBLAS_NUM_THREADS=1 "$venv/bin/python" studies/selfplay_fatigue.py "$@" --matches 4000; }
sample "$(last reply-calibration)" "$blocking" --fatigue off > "$out/calibration.txt" &
sample "$(last reply-fatigue-free)" "$free" --fatigue on > "$out/fatigue-free.txt" &
sample "$(last reply-fatigue-on)" "$(last selfplay-fatigue-on-seed4211)" --fatigue on > "$out/fatigue-on.txt" &
wait
for f in a b c d; do grep -h "training finished" runs/selfplay-fatigue/$f.log | sed 's/.*INFO //'; done > "$out/training.txt"
echo done
