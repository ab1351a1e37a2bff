#!/usr/bin/env bash
# Issue 43's bounded reproduction (root: a network namespace as a host; not in the test command):
# what a cut link does to the bytes Zenoh delivers, with Zenoh alone. A hub router here and a host
# router in a namespace (the soak's topology, launch/zenoh's files with the soak's 3 s lease);
# PUBLISHERS publishers in the namespace (transport/examples/cut_probe.rs: payloads whose every
# word names its publisher, message and word) and one subscriber here checking every word; with
# --down-bytes, as the weight snapshots go, a publisher here (id 200) and a subscriber in the
# namespace too. The host's link is cut CUTS times (down 4-10 s, up 10 s), then everything stops
# by itself. Results:
# docs/results/scale/wire-cuts/<label>/ (lines.jsonl: every summary and every payload not as
# sent, its pieces named; memory.csv: both routers' resident memory after each cut's link came
# back; summary.md).
#
#   sudo studies/wire_cuts.sh [--cuts 30] [--publishers 4] [--bytes 40000] [--every-ms 10]
#                             [--down-bytes 0] [--label NAME]
set -euo pipefail
cd "$(dirname "$0")/.."

cuts=30
publishers=4
bytes=40000
every_ms=10
down_bytes=0
label=zenoh-alone
while [ $# -gt 0 ]; do
  case "$1" in
    --cuts) cuts="$2"; shift 2 ;;
    --publishers) publishers="$2"; shift 2 ;;
    --bytes) bytes="$2"; shift 2 ;;
    --every-ms) every_ms="$2"; shift 2 ;;
    --down-bytes) down_bytes="$2"; shift 2 ;;
    --label) label="$2"; shift 2 ;;
    -h|--help) sed -n '2,14p' "$0"; exit 0 ;;
    *) echo "error: unknown option $1 (see --help)" >&2; exit 2 ;;
  esac
done
for value in "$cuts" "$publishers" "$every_ms"; do
  [[ "$value" =~ ^[1-9][0-9]{0,2}$ ]] || { echo "error: $value is not a count from 1 to 999" >&2; exit 2; }
done
[[ "$bytes" =~ ^[1-9][0-9]*(,[1-9][0-9]*)*$ ]] || { echo "error: --bytes takes sizes such as 40000 or 2000,40000,100000" >&2; exit 2; }
[[ "$down_bytes" =~ ^[0-9]+$ ]] || { echo "error: --down-bytes takes a size in bytes (0: none)" >&2; exit 2; }
[[ "$label" =~ ^[a-z0-9][a-z0-9-]*$ ]] || { echo "error: --label is a lower-case name" >&2; exit 2; }
[ "$(id -u)" = 0 ] || { echo "error: the reproduction makes a network namespace: run it as root" >&2; exit 2; }

source launch/env.sh
cargo build --release --bin tennis-router
cargo build --release -p tennis-transport --example cut_probe
bin=target/release
probe=$bin/examples/cut_probe
out=docs/results/scale/wire-cuts/$label
mkdir -p "$out"
work=$(mktemp -d)
port=7470
tag="wc$$"
for name in router host-router; do
  grep -v '^\s*//' "launch/zenoh/$name.json5" | tr -d '\n' | sed 's/}\s*$//; s/,\s*$//' > "$work/$name.json5"
  echo ', transport: { link: { tx: { lease: 3000, keep_alive: 3 } } } }' >> "$work/$name.json5"
done

pids=()
cleanup() {
  for pid in "${pids[@]}"; do kill -TERM "$pid" 2> /dev/null || true; done
  for pid in "${pids[@]}"; do wait "$pid" 2> /dev/null || true; done
  ip link del "${tag}h" 2> /dev/null || true
  ip netns del "$tag" 2> /dev/null || true
  rm -rf "$work"
}
trap cleanup EXIT
trap 'echo "interrupted"; exit 130' INT TERM

ip netns add "$tag"
ip link add "${tag}h" type veth peer name "${tag}n"
ip link set "${tag}n" netns "$tag"
ip addr add 10.215.1.1/30 dev "${tag}h"
ip link set "${tag}h" up
ip -n "$tag" addr add 10.215.1.2/30 dev "${tag}n"
ip -n "$tag" link set "${tag}n" up
ip -n "$tag" link set lo up

# Each cut is down 4-10 s and up 10 s: the probe runs for every cut's longest plus a margin.
seconds=$((cuts * 20 + 30))
"$bin/tennis-router" --config "$work/router.json5" --listen "tcp/127.0.0.1:$port" \
  --listen "tcp/10.215.1.1:$port" 2> "$work/hub.log" &
hub=$!
pids+=("$hub")
ip netns exec "$tag" "$bin/tennis-router" --config "$work/host-router.json5" \
  --listen "tcp/127.0.0.1:$((port + 1))" --connect "tcp/10.215.1.1:$port" 2> "$work/host.log" &
host_router=$!
pids+=("$host_router")
rss() { awk '/VmRSS/ {printf "%.1f", $2 / 1024}' "/proc/$1/status"; }
echo "cut,hub_mib,host_router_mib" > "$out/memory.csv"
sleep 2
"$probe" subscribe --connect "tcp/127.0.0.1:$port" --seconds "$((seconds + 5))" > "$work/subscribe-up.jsonl" &
subscribers=("$!")
publisher_pids=()
if [ "$down_bytes" -gt 0 ]; then
  ip netns exec "$tag" "$probe" subscribe --connect "tcp/127.0.0.1:$((port + 1))" \
    --seconds "$((seconds + 5))" > "$work/subscribe-down.jsonl" &
  subscribers+=("$!")
  sleep 1
  # About what the strategy preset's learner sends: a snapshot of this size every 50 ms.
  "$probe" publish --connect "tcp/127.0.0.1:$port" --id 200 --bytes "$down_bytes" --every-ms 50 \
    --seconds "$seconds" > "$work/publish-200.jsonl" &
  publisher_pids+=("$!")
fi
pids+=("${subscribers[@]}")
sleep 1
for id in $(seq 0 $((publishers - 1))); do
  ip netns exec "$tag" "$probe" publish --connect "tcp/127.0.0.1:$((port + 1))" --id "$id" \
    --bytes "$bytes" --every-ms "$every_ms" --seconds "$seconds" > "$work/publish-$id.jsonl" &
  publisher_pids+=("$!")
  pids+=("$!")
done

sleep 10
echo "0,$(rss "$hub"),$(rss "$host_router")" >> "$out/memory.csv"
for cut in $(seq 1 "$cuts"); do
  down=$((4 + RANDOM % 7))
  echo "cut $cut of $cuts: down $down s"
  ip link set "${tag}h" down
  sleep "$down"
  ip link set "${tag}h" up
  sleep 10
  echo "$cut,$(rss "$hub"),$(rss "$host_router")" >> "$out/memory.csv"
done
for pid in "${publisher_pids[@]}" "${subscribers[@]}"; do wait "$pid"; done

for file in "$work"/*.jsonl; do
  side=$(basename "$file" .jsonl)
  sed "s/^{/{\"file\": \"$side\", /" "$file"
done > "$out/lines.jsonl"
python3 studies/wire_cuts_summary.py "$out" "$cuts" "$publishers" "$bytes" "$every_ms" "$down_bytes"
