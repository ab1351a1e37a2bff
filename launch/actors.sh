#!/usr/bin/env bash
# One actor host of a cluster: starts this host's router (connected to the hub beside the
# learner) and N actors as its clients on this host's loopback, names each actor <host>-<i> so
# ids never collide across hosts, and stops them all when training ends or on Ctrl-C. A weight
# snapshot then crosses the network once to this host, whatever N (docs/scale.md).
#
#   launch/actors.sh --connect ENDPOINT --run-id ID [--actors N] [--host NAME] [--port P]
#                    [--seed S] [-- ACTOR FLAGS...]
#
# ENDPOINT: the hub router's (launch/local.sh --hub on the learner's machine), such as
# tcp/192.0.2.10:7447. --actors: 2 by default. --host: this host's name in the actor ids (default
# the short hostname). --port: the host router's port on 127.0.0.1 (7447; another per "host" when
# several run on one machine). Everything after `--` goes to every actor (`-- --lockstep 32`).
# Logs: runs/<run-id>/host-<host>/ (router.log, <host>-<i>.log).
set -euo pipefail
cd "$(dirname "$0")/.."

hub=""
run_id=""
actors=2
host=$(hostname -s 2> /dev/null || echo host)
port=7447
seed=0
actor_flags=()
while [ $# -gt 0 ]; do
  case "$1" in
    --connect) hub="$2"; shift 2 ;;
    --run-id) run_id="$2"; shift 2 ;;
    --actors) actors="$2"; shift 2 ;;
    --host) host="$2"; shift 2 ;;
    --port) port="$2"; shift 2 ;;
    --seed) seed="$2"; shift 2 ;;
    --) shift; actor_flags=("$@"); break ;;
    -h|--help) sed -n '2,14p' "$0"; exit 0 ;;
    *) echo "error: unknown option $1 (see --help)" >&2; exit 2 ;;
  esac
done
[ -n "$hub" ] || { echo "error: --connect ENDPOINT (the hub router's) is needed" >&2; exit 2; }
[ -n "$run_id" ] || { echo "error: --run-id ID (the learner's) is needed" >&2; exit 2; }
[[ "$actors" =~ ^[1-9][0-9]{0,3}$ ]] || { echo "error: --actors $actors is not a count from 1 to 9999" >&2; exit 2; }
[[ "$port" =~ ^[1-9][0-9]{0,4}$ ]] && [ "$port" -le 65535 ] || { echo "error: --port $port is not a port" >&2; exit 2; }
[[ "$host" =~ ^[A-Za-z0-9_][A-Za-z0-9_.-]{0,40}$ ]] || { echo "error: --host $host is not a name (A-Z a-z 0-9 _ - ., at most 41)" >&2; exit 2; }

source launch/env.sh
cargo build --release --bin tennis-router --bin tennis-actor
bin=target/release
logs="runs/$run_id/host-$host"
mkdir -p "$logs"
local_endpoint="tcp/127.0.0.1:$port"

pids=()
stop_all() {
  for pid in "${pids[@]}"; do kill -TERM "$pid" 2> /dev/null || true; done
  for pid in "${pids[@]}"; do wait "$pid" 2> /dev/null || true; done
  pids=()
}
trap stop_all EXIT
trap 'echo "interrupted: stopping this host'"'"'s actors and router"; exit 130' INT TERM

"$bin/tennis-router" --config launch/zenoh/host-router.json5 --listen "$local_endpoint" \
  --connect "$hub" 2> "$logs/router.log" &
router=$!
pids+=("$router")
for _ in $(seq 100); do grep -q routing "$logs/router.log" && break; sleep 0.1; done
grep -q routing "$logs/router.log" || { echo "error: the host router did not start: see $logs/router.log" >&2; exit 1; }
actor_pids=()
for i in $(seq 1 "$actors"); do
  "$bin/tennis-actor" --run-id "$run_id" --actor-id "$host-$i" --seed "$seed" \
    --config launch/zenoh/client.json5 --connect "$local_endpoint" "${actor_flags[@]}" \
    2> "$logs/$host-$i.log" &
  actor_pids+=("$!")
  pids+=("$!")
done
echo "host $host: router $router on $local_endpoint -> $hub; actors $host-1..$host-$actors: ${actor_pids[*]}"
echo "logs: $logs/"

# Actors stop by themselves on the learner's last snapshot.
status=0
for pid in "${actor_pids[@]}"; do wait "$pid" || status=$?; done
kill -TERM "$router" 2> /dev/null || true
wait "$router" 2> /dev/null || true
pids=()
grep -h "actor stopped" "$logs"/"$host"-*.log | sed 's/.*INFO //'
exit "$status"
