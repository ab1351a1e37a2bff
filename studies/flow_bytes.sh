#!/usr/bin/env bash
# Issue 43's flow-signal bytes against the number of actors: the learner (the paper preset,
# MATCHES matches) and 4, 16 and 64 actors on this machine, each run's flow signals from the
# learner's last line (what it published, before any fan-out). A host receives each signal sent
# to everyone once, and the signals on its own actors' keys: with acknowledgements on each actor's
# key, a host of 4 actors gets at most the signal to everyone plus 4 times the most sent to one
# actor; with one signal listing every actor (before), every host gets all of it. BIN: the
# directory of the binaries to measure (default target/release, built here), so that a build of
# an older commit can be measured beside. Writes docs/results/scale/flow-bytes/LABEL.md.
#
#   studies/flow_bytes.sh [--label after] [--bin DIR] [--matches 300]
set -euo pipefail
cd "$(dirname "$0")/.."

label=after
bin=target/release
matches=300
while [ $# -gt 0 ]; do
  case "$1" in
    --label) label="$2"; shift 2 ;;
    --bin) bin="$2"; shift 2 ;;
    --matches) matches="$2"; shift 2 ;;
    -h|--help) sed -n '2,11p' "$0"; exit 0 ;;
    *) echo "error: unknown option $1 (see --help)" >&2; exit 2 ;;
  esac
done
[[ "$label" =~ ^[a-z0-9][a-z0-9-]*$ ]] || { echo "error: --label is a lower-case name" >&2; exit 2; }
[[ "$matches" =~ ^[1-9][0-9]{0,5}$ ]] || { echo "error: --matches $matches is not a count" >&2; exit 2; }
[ -x "$bin/tennis-learner" ] && [ -x "$bin/tennis-actor" ] \
  || { echo "error: $bin holds no tennis-learner and tennis-actor" >&2; exit 2; }

source launch/env.sh
[ "$bin" != target/release ] || cargo build --release --bin tennis-learner --bin tennis-actor
out=docs/results/scale/flow-bytes
mkdir -p "$out"
source launch/processes.sh
{
  echo "# Flow-signal bytes against the actors: $label (studies/flow_bytes.sh)"
  echo
  echo "The learner (paper preset, $matches matches, listening on 127.0.0.1) and N actors on this"
  echo "machine; what the learner published. Per host of 4 actors: what one host's router receives."
  echo
  echo "| actors | seconds | flow signals | flow bytes | to everyone | to one actor, at most | per host of 4 actors, bytes/s |"
  echo "|---|---|---|---|---|---|---|"
} > "$out/$label.md"
for actors in 4 16 64; do
  run_id="flow-bytes-$label-$actors-$(date -u +%Y%m%dT%H%M%SZ)"
  mkdir -p "runs/$run_id/logs"
  port=$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
  "$bin/tennis-learner" run --run-id "$run_id" --matches "$matches" --seed 1 \
    --listen "tcp/127.0.0.1:$port" 2> "runs/$run_id/logs/learner.log" &
  learner=$!
  pids+=("$learner")
  for i in $(seq 1 "$actors"); do
    "$bin/tennis-actor" --run-id "$run_id" --actor-id "h$(( (i - 1) / 4 + 1 ))-$i" --seed "$i" \
      --connect "tcp/127.0.0.1:$port" 2> "runs/$run_id/logs/actor-$i.log" &
    pids+=("$!")
  done
  wait "$learner"
  for pid in "${pids[@]}"; do wait "$pid" 2> /dev/null || true; done
  pids=()
  line=$(grep "learner stopped" "runs/$run_id/logs/learner.log" | tail -1)
  value() { echo "$line" | grep -o " $1=[0-9.e+-]*" | cut -d= -f2; }
  python3 - "$actors" "$(value seconds)" "$(value flows)" "$(value flow_bytes)" \
    "$(value flow_bytes_to_everyone)" "$(value flow_bytes_to_one_actor_at_most)" >> "$out/$label.md" << 'EOF'
import sys
actors, seconds, flows, total, everyone, one = sys.argv[1:]
seconds, total = float(seconds), int(total)
if everyone:  # acknowledgements on each actor's key
    host = (int(everyone) + 4 * int(one)) / seconds
    print(f"| {actors} | {seconds:.1f} | {flows} | {total} | {everyone} | {one} | {host:,.0f} |")
else:  # one signal listing every actor, to every host
    print(f"| {actors} | {seconds:.1f} | {flows} | {total} | {total} | - | {total / seconds:,.0f} |")
EOF
  rm -rf "runs/$run_id/checkpoints"
done
cat "$out/$label.md"
