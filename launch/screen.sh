#!/usr/bin/env bash
# A screen for a pacing recipe (docs/results/pacing-protocol.md, "Screens"): free, on its own
# training seeds, apart from the protocol's table. The main job trains PRESET with the learner
# flags after `--` on seed S; its final checkpoint, the game's optimum and the point optimum play
# the same 4,000 matches at 0.90, each read by the game's values (the pacing protocol's second
# version's judging, `--targets pacing-2`, on the screens' evaluation seed 801801; the training
# time is not judged: screens run beside other work), and the verdict is
# appended to docs/results/pacing-protocol/screens.jsonl labelled with NAME, the seed and the
# flags; the judge's table, the run's training line and a 4,000-match sweep of its final weights
# at 0.90 (what it plays: the action usage by phase) go to screens/NAME-seed-S.md beside it; where
# the run trained a tabular learner (--tabular-bins), it is judged and swept the same way, its
# verdict labelled learner=tabular. The run's directory is deleted once judged (its final
# checkpoint copied to DIR first with `--keep DIR`).
#
#   launch/screen.sh --name NAME --seed S [--preset P] [--keep DIR] [-- LEARNER FLAGS...]
set -euo pipefail
cd "$(dirname "$0")/.."

name=""
seed=""
preset=strategy
keep=""
while [ $# -gt 0 ]; do
  case "$1" in
    --name) name="$2"; shift 2 ;;
    --seed) seed="$2"; shift 2 ;;
    --preset) preset="$2"; shift 2 ;;
    --keep) keep="$2"; shift 2 ;;
    --) shift; break ;;
    -h|--help) sed -n '2,15p' "$0"; exit 0 ;;
    *) echo "error: unknown option $1" >&2; exit 2 ;;
  esac
done
[ -n "$name" ] || { echo "error: --name NAME (the screen's label)" >&2; exit 2; }
[[ "$seed" =~ ^[0-9]+$ ]] || { echo "error: --seed $seed is not a whole number" >&2; exit 2; }

source launch/env.sh
out=docs/results/pacing-protocol
run_id="screen-$name-seed$seed"
rm -rf "runs/$run_id"
log="runs/$run_id.log"
mkdir -p runs
launch/local.sh --preset "$preset" --seed "$seed" --run-id "$run_id" -- "$@" > "$log" 2>&1
checkpoint=$(ls -d "runs/$run_id"/checkpoints/match-* | sort -V | tail -1)
mkdir -p "$out/screens"
{
  echo "# Screen $name, seed $seed: --preset $preset $*"
  echo
  grep -E "^training:" "$log"
  grep -ho "final weights: .*" "runs/$run_id/logs/learner.log" || true
  grep -ho "the run .*degraded at its end.*" "runs/$run_id/logs/evaluator.log" || true
  echo
  target/release/tennis-evaluator judge --targets pacing-2 --checkpoint "$checkpoint" --skills 0.9 \
    --seed 801801 --label screen="$name" --label seed="$seed" --label preset="$preset" \
    --label flags="$*" --json "$out/screens.jsonl"
  echo
  target/release/tennis-evaluator sweep --checkpoint "$checkpoint" --skills 0.9 --matches 4000 \
    --threads 2 2> /dev/null
  if [ -f "$checkpoint/tabular.msgpack" ]; then
    # The tabular learner trained beside the network on the same batches (--tabular-bins),
    # judged on the same matches (a verdict of its own, labelled learner=tabular), and what it
    # plays.
    echo
    target/release/tennis-evaluator judge --learner tabular --targets pacing-2 \
      --checkpoint "$checkpoint" --skills 0.9 --seed 801801 --label screen="$name" \
      --label seed="$seed" --label preset="$preset" --label flags="$*" --label learner=tabular \
      --json "$out/screens.jsonl"
    echo
    target/release/tennis-evaluator sweep --tabular "$checkpoint" --skills 0.9 --matches 4000 \
      --threads 2 2> /dev/null
  fi
} > "$out/screens/$name-seed-$seed.md"
tail -1 "$out/screens/$name-seed-$seed.md"
if [ -n "$keep" ]; then
  rm -rf "$keep" && mkdir -p "$(dirname "$keep")" && cp -r "$checkpoint" "$keep"
fi
rm -rf "runs/$run_id"
