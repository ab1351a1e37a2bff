#!/usr/bin/env bash
# One actor host of a cluster: starts this host's router (connected to the hub beside the
# learner) and N actors as its clients on this host's loopback, names each actor <host>-<i> so
# ids never collide across hosts, starts again an actor that dies (under its id, so it numbers on
# where the learner left it), and stops them all when training ends or on Ctrl-C. A weight
# snapshot then crosses the network once to this host, whatever N (docs/scale.md).
#
#   launch/actors.sh --connect ENDPOINT --run-id ID [--actors N] [--host NAME] [--port P]
#                    [--seed S] [--secure DIR] [-- ACTOR FLAGS...]
#
# ENDPOINT: the hub router's (launch/local.sh --hub on the learner's machine), such as
# tcp/192.0.2.10:7447. --actors: 2 by default. --host: this host's name in the actor ids (default
# the short hostname). --port: the host router's port on 127.0.0.1 (7447; another per "host" when
# several run on one machine). --secure DIR: the hub is secure (launch/local.sh --hub A --secure
# --hosts ..., or launch/zenoh/secure.sh --hosts): DIR holds ca.pem and this host's
# host-<host>.json5, host-<host>.pem and host-<host>-key.pem, and ENDPOINT is quic/<hub>:<port>.
# Everything after `--` goes to every actor (`-- --lockstep 32`).
# Logs: runs/<run-id>/host-<host>/ (router.log, <host>-<i>.log).
set -euo pipefail
cd "$(dirname "$0")/.."

hub=""
run_id=""
actors=2
host=$(hostname -s 2> /dev/null || echo host)
port=7447
seed=0
secure=""
actor_flags=()
while [ $# -gt 0 ]; do
  case "$1" in
    --connect) hub="$2"; shift 2 ;;
    --run-id) run_id="$2"; shift 2 ;;
    --actors) actors="$2"; shift 2 ;;
    --host) host="$2"; shift 2 ;;
    --port) port="$2"; shift 2 ;;
    --seed) seed="$2"; shift 2 ;;
    --secure) secure="$2"; shift 2 ;;
    --) shift; actor_flags=("$@"); break ;;
    -h|--help) sed -n '2,17p' "$0"; exit 0 ;;
    *) echo "error: unknown option $1 (see --help)" >&2; exit 2 ;;
  esac
done
[ -n "$hub" ] || { echo "error: --connect ENDPOINT (the hub router's) is needed" >&2; exit 2; }
[ -n "$run_id" ] || { echo "error: --run-id ID (the learner's) is needed" >&2; exit 2; }
[[ "$run_id" =~ ^[A-Za-z0-9_-][A-Za-z0-9_.-]{0,63}$ ]] || { echo "error: --run-id $run_id is not a run id (1 to 64 of A-Z a-z 0-9 _ - ., not starting with .)" >&2; exit 2; }
[[ "$actors" =~ ^[1-9][0-9]{0,3}$ ]] || { echo "error: --actors $actors is not a count from 1 to 9999" >&2; exit 2; }
[[ "$port" =~ ^[1-9][0-9]{0,4}$ ]] && [ "$port" -le 65535 ] || { echo "error: --port $port is not a port" >&2; exit 2; }
[[ "$host" =~ ^[A-Za-z0-9_][A-Za-z0-9_.-]{0,40}$ ]] || { echo "error: --host $host is not a name (A-Z a-z 0-9 _ - ., at most 41)" >&2; exit 2; }

router_config=(--config launch/zenoh/host-router.json5)
if [ -n "$secure" ]; then
  [ -f "$secure/host-$host.json5" ] || { echo "error: $secure/host-$host.json5 is missing (made by launch/zenoh/secure.sh --hosts for host $host)" >&2; exit 2; }
  [[ "$hub" == quic/* ]] || { echo "error: with --secure, --connect takes the hub's quic/ endpoint" >&2; exit 2; }
  router_config=(--config "$secure/host-$host.json5")
fi

source launch/env.sh
cargo build --release --bin tennis-router --bin tennis-actor
bin=target/release
logs="runs/$run_id/host-$host"
mkdir -p "$logs"
local_endpoint="tcp/127.0.0.1:$port"

source launch/processes.sh

start_router() {
  "$bin/tennis-router" "${router_config[@]}" --listen "$local_endpoint" \
    --connect "$hub" 2>> "$logs/router.log" &
  router=$!
  pids+=("$router")
}
declare -A index_of started_at quick_failures
start_actor() { # i: actor <host>-<i>, its log appended to (a restart keeps the history)
  "$bin/tennis-actor" --run-id "$run_id" --actor-id "$host-$1" --seed "$seed" \
    --config launch/zenoh/client.json5 --connect "$local_endpoint" "${actor_flags[@]}" \
    2>> "$logs/$host-$1.log" &
  index_of[$!]=$1
  started_at[$1]=$(date +%s)
  pids+=("$!")
}

start_router
wait_for_router "$logs/router.log"
for i in $(seq 1 "$actors"); do quick_failures[$i]=0; start_actor "$i"; done
echo "host $host: router $router on $local_endpoint -> $hub; actors $host-1..$host-$actors: ${!index_of[*]}"
echo "logs: $logs/"

# Supervision: an actor that stops by itself (exit 0: the learner's last snapshot) is done; one
# that dies (killed, crashed) is started again under its id at once, unless it died within 10 s
# of its start three times running (then its flags or the hub are wrong, and it is given up);
# the router is started again if it dies. The host stops when every actor is done or given up.
status=0
running=$actors
while [ "$running" -gt 0 ]; do
  code=0
  wait -n -p ended || code=$?
  if [ "$ended" = "$router" ]; then
    echo "the host router exited ($code): starting it again"
    start_router
    continue
  fi
  i=${index_of[$ended]}
  unset "index_of[$ended]"
  if [ "$code" -eq 0 ]; then
    running=$((running - 1))
  elif [ $(( $(date +%s) - started_at[$i] )) -lt 10 ] && [ $((quick_failures[$i] += 1)) -ge 3 ]; then
    echo "error: actor $host-$i failed three times within 10 s of its start (exit $code): see $logs/$host-$i.log" >&2
    status=$code
    running=$((running - 1))
  else
    [ $(( $(date +%s) - started_at[$i] )) -lt 10 ] || quick_failures[$i]=0
    echo "actor $host-$i exited ($code): starting it again"
    start_actor "$i"
  fi
done
kill -TERM "$router" 2> /dev/null || true
wait "$router" 2> /dev/null || true
pids=()
grep -h "actor stopped" "$logs"/"$host"-*.log | sed 's/.*INFO //'
exit "$status"
