#!/usr/bin/env bash
# Issue 43's TLS race, bounded (not in the test command): a router with mutual TLS (the
# certificates launch/zenoh/secure.sh makes; no access control, which the race does not need) and
# CLIENTS clients, each publishing and subscribing on one session
# (transport/examples/cut_probe.rs both: payloads whose every word names its sender), so that every
# link of the router is read and written at once, ROUNDS rounds of SECONDS each. Over Zenoh's TLS
# link (built for this study only, into target/tls-study: the product builds QUIC and not TLS) or
# over its QUIC link (the product's secure mode). Counts the processes that did not end well (a
# signal or an exit status other than 0) and the payloads not as sent.
#
#   studies/tls_race.sh --link tls|quic [--rounds 5] [--seconds 60] [--clients 3] [--every-ms 2]
#
# Results: docs/results/scale/tls-race/<link>/ (lines.jsonl: each process's summary and every
# payload not as sent; ends.txt: each process's exit status per round and, for one that died, its
# first words; round-R-NAME.err: the start of its standard error; summary.md).
set -euo pipefail
cd "$(dirname "$0")/.."

link=""
rounds=5
seconds=60
clients=3
every_ms=2
while [ $# -gt 0 ]; do
  case "$1" in
    --link) link="$2"; shift 2 ;;
    --rounds) rounds="$2"; shift 2 ;;
    --seconds) seconds="$2"; shift 2 ;;
    --clients) clients="$2"; shift 2 ;;
    --every-ms) every_ms="$2"; shift 2 ;;
    -h|--help) sed -n '2,14p' "$0"; exit 0 ;;
    *) echo "error: unknown option $1 (see --help)" >&2; exit 2 ;;
  esac
done
[[ "$link" =~ ^(tls|quic)$ ]] || { echo "error: --link takes tls or quic" >&2; exit 2; }
for value in "$rounds" "$seconds" "$clients" "$every_ms"; do
  [[ "$value" =~ ^[1-9][0-9]{0,2}$ ]] || { echo "error: $value is not a count from 1 to 999" >&2; exit 2; }
done

source launch/env.sh
build=(cargo build --release)
bin=target/release
if [ "$link" = tls ]; then
  export CARGO_TARGET_DIR=target/tls-study
  build+=(--features zenoh/transport_tls)
  bin=$CARGO_TARGET_DIR/release
fi
"${build[@]}" -p tennis-router
"${build[@]}" -p tennis-transport --example cut_probe
out=docs/results/scale/tls-race/$link
mkdir -p "$out"
: > "$out/lines.jsonl"
: > "$out/ends.txt"
rm -f "$out"/round-*.err
work=$(mktemp -d)
port=7480
ids=()
for i in $(seq 1 "$clients"); do ids+=("client-$i"); done
launch/zenoh/secure.sh "$work" "quic/127.0.0.1:$port" "${ids[@]}" > /dev/null
endpoint="$link/127.0.0.1:$port"
sed -i "s#quic/127.0.0.1:$port#$endpoint#" "$work"/client-*.json5
cat > "$work/plain-router.json5" << EOF
{
  mode: "router",
  listen: { endpoints: ["$endpoint"] },
  connect: { endpoints: [] },
  scouting: { multicast: { enabled: false }, gossip: { enabled: false } },
  transport: { link: { tls: {
    root_ca_certificate: "$work/ca.pem",
    enable_mtls: true,
    listen_private_key: "$work/router-key.pem",
    listen_certificate: "$work/router.pem",
  } } },
}
EOF

# What a process that died said first: its panic or abort message (the rest, the first 40 lines of
# its standard error, in round-R-NAME.err).
why() { # file, who
  echo "$2 said: $(grep -m 2 -E 'panicked|memory allocation|double free|corrupted|free\(\)|SIG|fatal|error' "$1" | cut -c 1-300 | tr '\n' ' ')" >> "$out/ends.txt"
}

pids=()
cleanup() {
  for pid in "${pids[@]}"; do kill "$pid" 2> /dev/null || true; done
  rm -rf "$work"
}
trap cleanup EXIT

for round in $(seq 1 "$rounds"); do
  "$bin/tennis-router" --config "$work/plain-router.json5" 2> "$work/router.log" &
  router=$!
  pids=("$router")
  sleep 2
  clients_pids=()
  for i in $(seq 1 "$clients"); do
    "$bin/examples/cut_probe" both --config "$work/client-$i.json5" --id "$i" --every-ms "$every_ms" \
      --seconds "$seconds" > "$work/client-$i.out" 2> "$work/client-$i.err" &
    clients_pids+=($!)
    pids+=($!)
  done
  for i in "${!clients_pids[@]}"; do
    status=0
    wait "${clients_pids[$i]}" || status=$?
    echo "round $round client-$((i + 1)) exit $status" >> "$out/ends.txt"
    sed "s/^{/{\"round\": $round, \"client\": $((i + 1)), /" "$work/client-$((i + 1)).out" >> "$out/lines.jsonl"
    if [ "$status" != 0 ]; then
      why "$work/client-$((i + 1)).err" "round $round client-$((i + 1))"
      head -40 "$work/client-$((i + 1)).err" > "$out/round-$round-client-$((i + 1)).err"
    fi
  done
  if kill -0 "$router" 2> /dev/null; then
    kill -INT "$router"
    status=0
    wait "$router" || status=$?
    echo "round $round router alive at the end, stopped: exit $status" >> "$out/ends.txt"
  else
    status=0
    wait "$router" || status=$?
    echo "round $round router died: exit $status" >> "$out/ends.txt"
    why "$work/router.log" "round $round router"
    grep -v ' WARN \| INFO \| DEBUG ' "$work/router.log" | head -40 > "$out/round-$round-router.err"
  fi
  pids=()
done

python3 - "$out" "$link" "$rounds" "$seconds" "$clients" "$every_ms" << 'EOF'
import json, re, sys
out, link, rounds, seconds, clients, every_ms = sys.argv[1:]
lines = [json.loads(l) for l in open(f"{out}/lines.jsonl") if l.strip()]
ends = open(f"{out}/ends.txt").read().splitlines()
received = [l for l in lines if l.get("role") == "subscribe"]
sent = sum(l["sent"] for l in lines if l.get("role") == "publish")
intact = sum(l["intact"] for l in received)
damaged = sum(l["not_as_sent"] for l in received)
bad = [e for e in ends if re.fullmatch(r"round \d+ client-\d+ exit [1-9]\d*", e)]
died = [e for e in ends if re.fullmatch(r"round \d+ router died: exit \d+", e)]
with open(f"{out}/summary.md", "w") as f:
    f.write(f"# Zenoh's {link.upper()} link loaded both ways ({rounds} rounds of {seconds} s, "
            f"{clients} clients, a 40,000-byte payload every {every_ms} ms each)\n\n")
    f.write(f"`studies/tls_race.sh --link {link} --rounds {rounds} --seconds {seconds} "
            f"--clients {clients} --every-ms {every_ms}`\n\n")
    f.write("| rounds | payloads sent | received intact | not as sent | clients that did not end well | rounds the router died |\n")
    f.write("|---|---|---|---|---|---|\n")
    f.write(f"| {rounds} | {sent:,} | {intact:,} | {damaged:,} | {len(bad)} | {len(died)} |\n\n")
    f.write("Each process's end (ends.txt):\n\n```\n" + "\n".join(ends) + "\n```\n")
print(open(f"{out}/summary.md").read())
EOF
