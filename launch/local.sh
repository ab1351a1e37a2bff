#!/usr/bin/env bash
# The main job: a training run as the distributed system, on this machine. Bootstraps libtorch,
# builds in release, then starts the learner (listening on 127.0.0.1), the evaluator and the
# actors (connecting to it), trains the preset (the paper's 1500-match curriculum by default, the
# strategy recipe or the pacing recipe), and stops every process it started
# when training ends or on Ctrl-C. Everything runs on two cores.
#
#   launch/local.sh [--preset paper|strategy|pacing] [--seed S] [--actors N] [--matches N]
#                   [--run-id ID] [--resume] [--port P] [--quick] [--secure]
#                   [--hub ADDRESS [--hosts H1,H2...]] [--sweep-every UPDATES]
#                   [--sweep-skills S1,S2...] [-- LEARNER FLAGS...]
#
# Everything after `--` goes to the learner as it is (`-- --lr 1e-5 --replay-capacity 5000000`:
# any flag of `tennis-learner run`, docs/flags.md), so a setting can be tried in the main job;
# every preset's learner but the paper's splits its updates over both cores (the preset's
# `--threads 2`) unless they say.
# --sweep-every: the evaluator sweeps once the newest snapshot is this many updates past the
# last one swept (default 50000; a self-playing run's exact exploitability is logged at each
# sweep); --sweep-skills: the skills it sweeps (default 0.5,0.7,0.9,1).
# --quick: 60 matches and small sweeps, about half a minute. --secure: a throwaway CA and
# certificates for the run (runs/<run-id>/secure/), a tennis-router in the middle with mutual TLS
# and each role's access control (launch/zenoh/secure.sh), every process its client. --hub: a
# tennis-router listening on tcp/ADDRESS:P (0.0.0.0 for every interface) as the cluster's hub,
# the learner, evaluator and local actors its clients; other hosts join with launch/actors.sh
# --connect tcp/<this host>:P (--actors 0: none here; docs/scale.md). --hub with --secure: the hub
# with mutual TLS and the roles, admitting the routers of --hosts only (certificates in
# runs/<run-id>/secure/: copy ca.pem and host-<H>* to host H, which joins with launch/actors.sh
# --secure DIR); ADDRESS is then the one the hosts reach, and actors join only that way.
# Results: runs/<run-id>/ (report.html, eval-report.md, eval.jsonl, train.jsonl, TensorBoard
# files, checkpoints, and each process's log under logs/).
set -euo pipefail
cd "$(dirname "$0")/.."

actors=2
matches=()
preset=paper
seed=0
run_id=""
resume=""
port=7447
secure=""
hub=""
hosts=""
eval_matches=200
every_updates=50000
sweep_skills=0.5,0.7,0.9,1
learner_flags=()
while [ $# -gt 0 ]; do
  case "$1" in
    --actors) actors="$2"; shift 2 ;;
    --matches) matches=(--matches "$2"); shift 2 ;;
    --preset) preset="$2"; shift 2 ;;
    --seed) seed="$2"; shift 2 ;;
    --run-id) run_id="$2"; shift 2 ;;
    --resume) resume="--resume"; shift ;;
    --port) port="$2"; shift 2 ;;
    --quick) matches=(--matches 60); eval_matches=50; every_updates=10000; shift ;;
    --secure) secure=1; shift ;;
    --hub) hub="$2"; shift 2 ;;
    --hosts) hosts="$2"; shift 2 ;;
    --sweep-every) every_updates="$2"; shift 2 ;;
    --sweep-skills) sweep_skills="$2"; shift 2 ;;
    --) shift; learner_flags=("$@"); break ;;
    -h|--help) sed -n '2,30p' "$0"; exit 0 ;;
    *) echo "unknown option $1" >&2; exit 2 ;;
  esac
done
[[ "$actors" =~ ^[0-9]{1,4}$ ]] || { echo "error: --actors $actors is not a count" >&2; exit 2; }
[[ "$every_updates" =~ ^[1-9][0-9]{0,9}$ ]] || { echo "error: --sweep-every $every_updates is not a count of updates" >&2; exit 2; }
[[ "$sweep_skills" =~ ^[0-9.]+(,[0-9.]+)*$ ]] || { echo "error: --sweep-skills $sweep_skills is not a list of skills (0.5,0.9)" >&2; exit 2; }
if [ -n "$hub" ]; then
  [[ "$hub" =~ ^[0-9.]+$ ]] || { echo "error: --hub $hub is not an IPv4 address" >&2; exit 2; }
  if [ -n "$secure" ]; then
    [ "$hub" != 0.0.0.0 ] || { echo "error: with --secure, --hub takes the address the hosts reach (its certificate names it)" >&2; exit 2; }
    [ -n "$hosts" ] || { echo "error: --hub with --secure needs --hosts H1,H2,... (the hosts whose routers it admits)" >&2; exit 2; }
    [ "$actors" = 0 ] || { echo "error: --hub with --secure: actors join through launch/actors.sh --secure; give --actors 0" >&2; exit 2; }
  fi
fi
[ -z "$hosts" ] || [ -n "$hub" ] || { echo "error: --hosts goes with --hub" >&2; exit 2; }
[ -n "$run_id" ] || run_id="distributed-$preset-seed$seed-$(date -u +%Y%m%dT%H%M%SZ)"
if [ -n "$resume" ] && [ ! -d "runs/$run_id" ]; then
  echo "--resume needs the --run-id of an existing run under runs/" >&2
  exit 2
fi

source launch/env.sh
cargo build --release --workspace --bins

run_dir="runs/$run_id"
logs="$run_dir/logs"
mkdir -p "$logs"
bin=target/release
actor_ids=()
for i in $(seq 1 "$actors"); do actor_ids+=("actor-$i"); done
if [ -n "$secure" ]; then
  debian_package openssl openssl || { echo "error: --secure needs openssl" >&2; exit 2; }
  if [ -n "$hub" ]; then
    endpoint="quic/$hub:$port"
    IFS=, read -r -a host_names <<< "$hosts"
    launch/zenoh/secure.sh --hosts "$run_dir/secure" "$endpoint" "${host_names[@]}"
  else
    endpoint="quic/127.0.0.1:$port"
    launch/zenoh/secure.sh "$run_dir/secure" "$endpoint" "${actor_ids[@]}"
  fi
  # Each process a client of the router, with its certificate and nothing else.
  zenoh_of() { echo "--config $run_dir/secure/$1.json5"; }
elif [ -n "$hub" ]; then
  endpoint="tcp/$hub:$port"
  here="tcp/${hub/#0.0.0.0/127.0.0.1}:$port"
  # Each process a client of the hub router.
  zenoh_of() { echo "--config launch/zenoh/client.json5 --connect $here"; }
else
  endpoint="tcp/127.0.0.1:$port"
  zenoh_of() { if [ "$1" = learner ]; then echo "--listen $endpoint"; else echo "--connect $endpoint"; fi; }
fi
# Bound every process to two cores where the machine has more.
cores=()
if command -v taskset > /dev/null && [ "$(nproc)" -gt 2 ]; then cores=(taskset -c 0,1); fi

source launch/processes.sh

started=$(date +%s)
if [ -n "$secure" ] || [ -n "$hub" ]; then
  if [ -n "$secure" ]; then router_config=(--config "$run_dir/secure/router.json5")
  else router_config=(--config launch/zenoh/router.json5 --listen "$endpoint"); fi
  "${cores[@]}" "$bin/tennis-router" "${router_config[@]}" 2> "$logs/router.log" &
  router=$!
  pids+=("$router")
  wait_for_router "$logs/router.log"
fi
"${cores[@]}" "$bin/tennis-learner" run --run-id "$run_id" --preset "$preset" --seed "$seed" \
  "${matches[@]}" $(zenoh_of learner) $resume "${learner_flags[@]}" 2> "$logs/learner.log" &
learner=$!
pids+=("$learner")
"${cores[@]}" "$bin/tennis-evaluator" watch --run-id "$run_id" $(zenoh_of evaluator) \
  --matches "$eval_matches" --every-updates "$every_updates" --skills "$sweep_skills" \
  2> "$logs/evaluator.log" &
evaluator=$!
pids+=("$evaluator")
actor_pids=()
for i in $(seq 1 "$actors"); do
  "${cores[@]}" "$bin/tennis-actor" --run-id "$run_id" --actor-id "actor-$i" --seed "$((seed * 1000 + i))" \
    $(zenoh_of "actor-$i") 2> "$logs/actor-$i.log" &
  actor_pids+=("$!")
  pids+=("$!")
done
echo "run $run_id: learner $learner, evaluator $evaluator, actors ${actor_pids[*]:-none here} on $endpoint"
echo "follow: tail -f $logs/learner.log"

status=0
wait "$learner" || status=$?
trained=$(date +%s)
if [ "$status" -ne 0 ]; then
  echo "the learner failed (exit $status): see $logs/learner.log" >&2
  exit "$status"
fi
# Actors and the evaluator stop by themselves on the learner's last snapshot; the evaluator
# first sweeps it and writes the report.
for pid in "${actor_pids[@]}" "$evaluator"; do wait "$pid" || status=$?; done
pids=()
if [ -n "$secure" ] || [ -n "$hub" ]; then kill -TERM "$router"; wait "$router" || true; fi
finished=$(date +%s)

echo
echo "training: $((trained - started)) s; with the final evaluation: $((finished - started)) s"
grep -h "learner stopped" "$logs/learner.log" | tail -1 | sed 's/.*INFO //'
grep -h "actor stopped" "$logs"/actor-*.log 2> /dev/null | sed 's/.*INFO //' || true
# Which weights the run ended with, and whether they play below its second half's best snapshot.
grep -ho "final weights: .*" "$logs/learner.log" | tail -1 || true
grep -ho "the run .*degraded at its end.*" "$logs/evaluator.log" | tail -1 || true
if [ -n "$secure" ]; then
  # One session per Zenoh id; the router's access control names each by its certificate.
  sessions=$(grep -o '[0-9a-f]* on [^ ]*CertCommonName([^)]*)' "$logs/router.log" | sort -u)
  echo "router: sessions admitted by certificate: $(grep -o 'CertCommonName([^)]*)' <<< "$sessions" | sed 's/CertCommonName(\(.*\))/\1/' | sort | uniq -c | xargs)"
fi
echo
echo "report: $run_dir/report.html (figures and tables beside the baselines; open it in a browser)"
echo "results in $run_dir/: eval-report.md (the same tables), eval.jsonl, train.jsonl,"
echo "tensorboard/ and eval-tensorboard/ (tensorboard --logdir $run_dir), checkpoints/, logs/"
exit "$status"
