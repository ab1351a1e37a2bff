#!/usr/bin/env bash
# The host topology under abuse for a while (root: network namespaces as hosts; not in the test
# command): a hub router, the learner and the evaluator on this side, HOSTS hosts of ACTORS
# actors, each host a network namespace with its own router started by launch/actors.sh. For
# MINUTES minutes an actor on a random host is killed (SIGKILL) every 15-30 s (actors.sh starts it
# again under its id), and a random host's link is cut for 4-10 s every 25-40 s; the resident memory of
# the learner, the hub and every host router is sampled every 15 s. Then the learner is stopped
# (SIGTERM: final checkpoint and weights) and the run checked: every match logged once, nothing
# rejected, each actor that ended with its report has sent = acknowledged + waiting (a killed
# one's unacknowledged transitions die with it, by design: its successor numbers on from what the
# learner took). Results as it goes:
# docs/results/scale/soak/ (memory.csv, events.log, summary.md).
#
#   sudo launch/soak.sh [--minutes 20] [--hosts 4] [--actors 4]
set -euo pipefail
cd "$(dirname "$0")/.."

minutes=20
hosts=4
actors=4
while [ $# -gt 0 ]; do
  case "$1" in
    --minutes) minutes="$2"; shift 2 ;;
    --hosts) hosts="$2"; shift 2 ;;
    --actors) actors="$2"; shift 2 ;;
    -h|--help) sed -n '2,12p' "$0"; exit 0 ;;
    *) echo "error: unknown option $1 (see --help)" >&2; exit 2 ;;
  esac
done
for value in "$minutes" "$hosts" "$actors"; do
  [[ "$value" =~ ^[1-9][0-9]?$ ]] || { echo "error: $value is not a count from 1 to 99" >&2; exit 2; }
done
[ "$(id -u)" = 0 ] || { echo "error: the soak makes network namespaces: run it as root" >&2; exit 2; }

source launch/env.sh
cargo build --release --workspace --bins
bin=target/release
out=docs/results/scale/soak
mkdir -p "$out"
run_id="soak-$(date -u +%Y%m%dT%H%M%SZ)"
run_dir="runs/$run_id"
mkdir -p "$run_dir/logs"
port=7460
tag="sk$$"
lease="$run_dir/lease.json5"
# A 3 s Zenoh lease, so that a cut link closes its sessions soon (merged into the shipped files).
for name in router client host-router; do
  grep -v '^\s*//' "launch/zenoh/$name.json5" | tr -d '\n' | sed 's/}\s*$//; s/,\s*$//' \
    > "$run_dir/$name.json5"
  echo ', transport: { link: { tx: { lease: 3000, keep_alive: 3 } } } }' >> "$run_dir/$name.json5"
done

pids=()
links=()
cleanup() {
  for pid in "${pids[@]}"; do kill -TERM "$pid" 2> /dev/null || true; done
  for pid in "${pids[@]}"; do wait "$pid" 2> /dev/null || true; done
  for h in $(seq 0 "$hosts"); do
    ip link del "${tag}h$h" 2> /dev/null || true
    ip netns del "$tag-$h" 2> /dev/null || true
  done
}
trap cleanup EXIT
trap 'echo "interrupted"; exit 130' INT TERM

# Namespace 0 holds the learner (its link's counters are its traffic); 1..HOSTS are the hosts.
for h in $(seq 0 "$hosts"); do
  ip netns add "$tag-$h"
  ip link add "${tag}h$h" type veth peer name "${tag}n$h"
  ip link set "${tag}n$h" netns "$tag-$h"
  ip addr add "10.214.$h.1/30" dev "${tag}h$h"
  ip link set "${tag}h$h" up
  ip -n "$tag-$h" addr add "10.214.$h.2/30" dev "${tag}n$h"
  ip -n "$tag-$h" link set "${tag}n$h" up
  ip -n "$tag-$h" link set lo up
done
listen=(--listen "tcp/127.0.0.1:$port")
for h in $(seq 0 "$hosts"); do listen+=(--listen "tcp/10.214.$h.1:$port"); done
"$bin/tennis-router" --config "$run_dir/router.json5" "${listen[@]}" 2> "$run_dir/logs/hub.log" &
hub=$!
pids+=("$hub")
sleep 1
ip netns exec "$tag-0" "$bin/tennis-learner" run --run-id "$run_id" --matches 100000000 \
  --max-steps 120 --config "$run_dir/client.json5" --connect "tcp/10.214.0.1:$port" \
  2> "$run_dir/logs/learner.log" &
learner=$!
pids+=("$learner")
"$bin/tennis-evaluator" watch --run-id "$run_id" --config "$run_dir/client.json5" \
  --connect "tcp/127.0.0.1:$port" --skills 0.5 --matches 20 --every-updates 200000 \
  2> "$run_dir/logs/evaluator.log" &
pids+=("$!")
declare -A host_pid
for h in $(seq 1 "$hosts"); do
  ip netns exec "$tag-$h" launch/actors.sh --connect "tcp/10.214.$h.1:$port" --run-id "$run_id" \
    --actors "$actors" --host "h$h" -- --lockstep 4 --status-every 5 \
    > "$run_dir/logs/host-h$h.out" 2>&1 &
  host_pid[$h]=$!
  pids+=("$!")
done

events="$out/events.log"
memory="$out/memory.csv"
: > "$events"
echo "seconds,learner_mib,hub_mib,$(seq -s, -f 'host%g_router_mib' 1 "$hosts")" > "$memory"
rss() { awk '/VmRSS/ {printf "%.1f", $2 / 1024}' "/proc/$1/status" 2> /dev/null || echo ""; }
host_router() { pgrep -P "${host_pid[$1]}" -f tennis-router | head -1; }
actor_pid() { pgrep -f -- "tennis-actor --run-id $run_id --actor-id h$1-$2 " | head -1; }
log() { echo "$(( $(date +%s) - started )) s: $*" | tee -a "$events"; }

started=$(date +%s)
end=$((started + minutes * 60))
next_kill=$((started + 15 + RANDOM % 15))
next_cut=$((started + 60 + RANDOM % 15))
next_sample=$started
kills=0
cuts=0
while [ "$(date +%s)" -lt "$end" ]; do
  now=$(date +%s)
  if [ "$now" -ge "$next_sample" ]; then
    row="$((now - started)),$(rss "$learner"),$(rss "$hub")"
    for h in $(seq 1 "$hosts"); do row+=",$(rss "$(host_router "$h")")"; done
    echo "$row" >> "$memory"
    next_sample=$((now + 15))
  fi
  if [ "$now" -ge "$next_kill" ]; then
    h=$((1 + RANDOM % hosts))
    a=$((1 + RANDOM % actors))
    victim=$(actor_pid "$h" "$a" || true)
    if [ -n "$victim" ]; then
      # launch/actors.sh starts it again under its id.
      kill -KILL "$victim"
      kills=$((kills + 1))
      log "killed actor h$h-$a (pid $victim)"
    fi
    next_kill=$((now + 15 + RANDOM % 15))
  fi
  if [ "$now" -ge "$next_cut" ]; then
    h=$((1 + RANDOM % hosts))
    down=$((4 + RANDOM % 7))
    log "cut host h$h's link for $down s"
    ip link set "${tag}h$h" down
    sleep "$down"
    ip link set "${tag}h$h" up
    cuts=$((cuts + 1))
    next_cut=$((now + 25 + RANDOM % 15))
  fi
  sleep 1
done

# SIGTERM: the learner writes its final checkpoint and weights; actors play on without it (a
# stopped learner is not the end of training for them), so each host is then stopped too.
log "stopping the learner (SIGTERM), then every host's actors and router"
kill -TERM "$learner"
wait "$learner"
for pid in "${host_pid[@]}"; do kill -TERM "$pid" 2> /dev/null || true; done
for pid in "${host_pid[@]}"; do wait "$pid" 2> /dev/null || true; done

python3 - "$run_dir" "$out" "$minutes" "$hosts" "$actors" "$kills" "$cuts" << 'EOF'
import csv, glob, json, re, sys
run_dir, out, minutes, hosts, actors, kills, cuts = sys.argv[1:]
matches = [json.loads(l)["match"] for l in open(f"{run_dir}/train.jsonl")]
once = matches == list(range(len(matches)))
learner = open(f"{run_dir}/logs/learner.log").read()
stopped = [l for l in learner.splitlines() if "learner stopped" in l][-1]
taken = int(re.search(r"transitions=(\d+)", stopped).group(1))
rejected = sorted(set(re.findall(r'rejected a message: ([^\n]*?) reason', learner)))
counted = (re.findall(r"rejected=(\{[^}]*\})", learner) or ["{}"])[-1]
ignored = {}
for path in glob.glob(f"{run_dir}/host-*/h*-*.log"):
    for reason in re.findall(r'ignored a message: [^\n]*? reason="?([a-z_]+)', open(path).read()):
        ignored[reason] = ignored.get(reason, 0) + 1
balanced, alive = 0, 0
for path in glob.glob(f"{run_dir}/host-*/h*-*.log"):
    text = open(path).read()
    reports = re.findall(r"steps: (\d+), batches: \d+, transitions_acknowledged: (\d+), transitions_unacknowledged: (\d+)", text)
    if reports:
        sent, acked, waiting = map(int, reports[-1])
        alive += 1
        balanced += sent == acked + waiting
rows = list(csv.DictReader(open(f"{out}/memory.csv")))
def drift(column):
    # After two minutes of warm-up (the replay buffer filling, the first sweeps).
    values = [float(r[column]) for r in rows if r[column] and float(r[column]) > 0 and int(r["seconds"]) >= 120]
    if len(values) < 4:
        return "n/a"
    quarter = max(1, len(values) // 4)
    first, last = sum(values[:quarter]) / quarter, sum(values[-quarter:]) / quarter
    return f"{first:.0f} -> {last:.0f} MiB ({100 * (last - first) / first:+.1f}%)"
with open(f"{out}/summary.md", "w") as f:
    f.write(f"# Soak: {hosts} hosts x {actors} actors, {minutes} minutes (launch/soak.sh)\n\n")
    f.write(f"- run {run_dir.split('/')[-1]}: {len(matches)} matches logged, each once: {once}\n")
    restarts = sum(open(p).read().count("starting it again") for p in glob.glob(f"{run_dir}/logs/host-*.out"))
    f.write(f"- actors killed (SIGKILL): {kills}, started again under their ids by launch/actors.sh: {restarts}; host links cut: {cuts}\n")
    f.write(f"- the learner took {taken} transitions; messages rejected, by reason: {counted} ({'; '.join(rejected) if rejected else 'none'}); "
            f"messages the actors ignored, by reason: {ignored or 'none'}\n")
    f.write(f"- actors that ended with a report: {alive}, with sent = acknowledged + waiting: {balanced}\n")
    f.write(f"- resident memory after two minutes, mean of the first quarter of samples -> the last: learner {drift('learner_mib')}, hub {drift('hub_mib')}")
    for h in range(1, int(hosts) + 1):
        f.write(f", host {h} router {drift(f'host{h}_router_mib')}")
    f.write("\n- every event: events.log; memory every 15 s: memory.csv\n\n")
    f.write("| minute | " + " | ".join(rows[0].keys()) + " |\n|" + "---|" * (len(rows[0]) + 1) + "\n")
    for r in rows[::20]:
        f.write(f"| {int(r['seconds']) // 60} | " + " | ".join(r.values()) + " |\n")
print(open(f"{out}/summary.md").read())
EOF
