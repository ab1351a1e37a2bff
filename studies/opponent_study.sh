#!/usr/bin/env bash
# Agents trained against each playing style (docs/results/opponents.md): for each style and
# skill, one training seed of the strategy preset against it (`tennis-learner local --preset
# strategy --opponent STYLE --curriculum fixed:SKILL --no-fatigue --threads 1`, two runs at a time),
# then its final weights against the style over 4000 matches (studies/opponent_eval.py: fatigue
# off, the sweeps' evaluation seed) beside the exact best response. Writes
# docs/results/opponents/trained-STYLE-SKILL-mMATCHES.txt as each finishes.
#
#   studies/opponent_study.sh [--matches N]     (default 4000 training matches)
set -euo pipefail
cd "$(dirname "$0")/.."
source launch/env.sh
matches=4000
[ "${1:-}" = "--matches" ] && matches="$2"
cargo build --release --quiet -p tennis-learner --bins
venv="${XDG_CACHE_HOME:-$HOME/.cache}/tennis-rl/opponents-venv"
[ -x "$venv/bin/python" ] || python3 -m venv "$venv"
"$venv/bin/pip" install --quiet ./python
out=docs/results/opponents
mkdir -p "$out" runs/opponents
one() {
  local style=$1 skill=$2 run="$1-$2-m$matches-seed1"
  rm -rf "runs/opponents/$run"
  target/release/tennis-learner local --preset strategy --opponent "$style" \
    --curriculum "fixed:$skill" --no-fatigue --matches "$matches" --seed 1 --threads 1 \
    --runs-dir runs/opponents --run-id "$run" > "runs/opponents/$run.log" 2>&1
  {
    grep "training finished" "runs/opponents/$run.log" | sed 's/.*INFO //'
    OPENBLAS_NUM_THREADS=1 "$venv/bin/python" studies/opponent_eval.py \
      "runs/opponents/$run/checkpoints/match-$(printf %05d "$matches")" \
      --opponent "$style" --skill "$skill"
  } > "$out/trained-$style-$skill-m$matches.txt"
  echo "$style $skill done"
}
pids=()
for skill in 0.5 0.7; do
  for style in baseliner net-rusher counterpuncher big-server; do
    one "$style" "$skill" &
    pids+=($!)
    if [ "${#pids[@]}" -ge 2 ]; then wait "${pids[0]}"; pids=("${pids[@]:1}"); fi
  done
done
for pid in "${pids[@]}"; do wait "$pid"; done
