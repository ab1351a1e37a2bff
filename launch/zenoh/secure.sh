#!/usr/bin/env bash
# The secure topology's configurations: a private CA, one certificate per process (its common name
# is its role, and an actor's is its actor id), and the Zenoh configurations of a router in the
# middle with mutual TLS and access control, and of the learner, the evaluator and each actor as
# its clients. Roles bound to certificates, enforced by the router:
#   learner    puts weights, league members, flow and its status; answers weight and league
#              queries; receives transitions and summaries
#   actor <id> puts only tennis/<run>/transitions/<id> and summaries/<id>; gets weights, the
#              league and flow
#   evaluator  only subscribes and queries (weights, flow, the learner's status)
# Anything else is denied (default deny), and a client without a certificate of this CA cannot
# connect at all.
#
#   launch/zenoh/secure.sh DIR ROUTER_ENDPOINT ACTOR_ID...
#   e.g. launch/zenoh/secure.sh certs quic/127.0.0.1:7448 actor-1 actor-2
#   launch/zenoh/secure.sh --hosts DIR HUB_ENDPOINT HOST...
#   e.g. launch/zenoh/secure.sh --hosts certs quic/192.0.2.10:7448 h1 h2
#
# --hosts: the host topology (docs/scale.md). The router is the hub; each host's router is its
# client with a certificate of its own (CN host-<HOST>), and the hub lets it put only the keys of
# its own actors, <HOST>-<i> (a host is the unit of trust: its router listens on the host's
# loopback only, plain, and its actors need no certificate). Writes host-<HOST>.json5 (the host
# router's configuration, for launch/actors.sh --secure DIR) instead of one file per actor.
#
# Writes into DIR: ca.pem (and ca-key.pem, keep it private), <name>.pem and <name>-key.pem for
# router, learner, evaluator and every actor, and router.json5, learner.json5, evaluator.json5,
# <actor-id>.json5. The router's certificate names the ROUTER_ENDPOINT's host (an IP address or a
# DNS name). Start with: tennis-router --config DIR/router.json5, then every process with
# --config DIR/<its name>.json5. Needs openssl.
set -euo pipefail

hosts_mode=""
if [ "${1:-}" = --hosts ]; then hosts_mode=1; shift; fi
if [ $# -lt 3 ]; then
  sed -n '2,28p' "$0" >&2
  exit 2
fi
dir=$1
endpoint=$2
shift 2
actors=("$@")
host=${endpoint#quic/}
host=${host%:*}
host=${host#[}
host=${host%]}
# QUIC (TLS 1.3 over UDP) and not Zenoh's TLS link, which reads and writes one rustls connection
# from two tasks at once (docs/reliability.md); QUIC keeps a stream for each direction.
[[ "$endpoint" == quic/*:* ]] || { echo "error: $endpoint is not a quic/<host>:<port> endpoint" >&2; exit 2; }
for name in "${actors[@]}"; do
  # The actor ids tennis_process::parse_id accepts, and not a role's name (a host's name leaves
  # room for its actors' -<i>, as launch/actors.sh checks it).
  if [ -n "$hosts_mode" ]; then
    [[ "$name" =~ ^[A-Za-z0-9_][A-Za-z0-9_.-]{0,40}$ ]] \
      || { echo "error: $name is not a host name (A-Z a-z 0-9 _ - ., at most 41)" >&2; exit 2; }
  elif ! [[ "$name" =~ ^[A-Za-z0-9_-][A-Za-z0-9_.-]{0,63}$ ]] || [[ "$name" =~ ^(router|learner|evaluator|ca)$ ]]; then
    echo "error: $name is not an actor id (1 to 64 of A-Z a-z 0-9 _ - ., not starting with ., not a role)" >&2
    exit 2
  fi
done
# Who connects to the router for the actors, and the key chunk each may put under: every actor
# for itself, or each host's router for all of its actors.
subjects=()
owned=()
for name in "${actors[@]}"; do
  if [ -n "$hosts_mode" ]; then subjects+=("host-$name"); owned+=("$name-\$*")
  else subjects+=("$name"); owned+=("$name"); fi
done
command -v openssl > /dev/null || { echo "error: openssl is needed (apt-get install openssl)" >&2; exit 2; }

mkdir -p "$dir"
dir=$(cd "$dir" && pwd)
umask 077
if [[ "$host" =~ ^[0-9.]+$ || "$host" == *:* ]]; then san="IP:$host"; else san="DNS:$host"; fi

openssl req -x509 -newkey ec -pkeyopt ec_paramgen_curve:P-256 -nodes -days 7 \
  -subj "/CN=tennis-rl-ca-$(date -u +%Y%m%dT%H%M%SZ)-$$" \
  -addext "basicConstraints=critical,CA:TRUE" -addext "keyUsage=critical,keyCertSign,cRLSign" \
  -keyout "$dir/ca-key.pem" -out "$dir/ca.pem" 2> /dev/null
certificate() { # name, subjectAltName
  openssl req -newkey ec -pkeyopt ec_paramgen_curve:P-256 -nodes -subj "/CN=$1" \
    -keyout "$dir/$1-key.pem" -out "$dir/$1.csr" 2> /dev/null
  openssl x509 -req -in "$dir/$1.csr" -CA "$dir/ca.pem" -CAkey "$dir/ca-key.pem" -CAcreateserial \
    -days 7 -out "$dir/$1.pem" -extfile <(printf '%s\n' \
      "basicConstraints=critical,CA:FALSE" "keyUsage=critical,digitalSignature" \
      "extendedKeyUsage=serverAuth,clientAuth" "subjectAltName=$2") 2> /dev/null
  rm "$dir/$1.csr"
}
certificate router "$san"
for name in learner evaluator "${subjects[@]}"; do certificate "$name" "DNS:$name"; done
rm -f "$dir/ca.srl"

client() { # name: a client of the router, authenticated by its certificate
  cat > "$dir/$1.json5" << EOF
// $1: a client of the router at $endpoint, authenticated by its certificate (CN=$1).
{
  mode: "client",
  // Waits up to a minute for the router, then gives up with an error.
  connect: { endpoints: ["$endpoint"], timeout_ms: { client: 60000 } },
  listen: { endpoints: [] },
  scouting: { multicast: { enabled: false } },
  transport: { link: { tls: {
    root_ca_certificate: "$dir/ca.pem",
    enable_mtls: true,
    connect_private_key: "$dir/$1-key.pem",
    connect_certificate: "$dir/$1.pem",
  } } },
}
EOF
}
host_router() { # host: its router, listening on its loopback for its actors, the hub's client
  cat > "$dir/host-$1.json5" << EOF
// The router of host $1: its actors connect to it on this host's loopback (plain: only
// processes on this host reach it), and it connects to the hub at $endpoint with its
// certificate (CN=host-$1), which lets it put only the keys of actors $1-<i>.
{
  mode: "router",
  listen: { endpoints: ["tcp/127.0.0.1:7447"] },
  connect: { endpoints: ["$endpoint"] },
  scouting: { multicast: { enabled: false }, gossip: { enabled: false } },
  transport: { link: { tls: {
    root_ca_certificate: "$dir/ca.pem",
    enable_mtls: true,
    connect_private_key: "$dir/host-$1-key.pem",
    connect_certificate: "$dir/host-$1.pem",
  } } },
}
EOF
}
client learner
client evaluator
for name in "${actors[@]}"; do
  if [ -n "$hosts_mode" ]; then host_router "$name"; else client "$name"; fi
done

quoted() { local out="" item; for item in "$@"; do out+="\"$item\", "; done; printf '%s' "${out%, }"; }
actor_rules=""
actor_subjects=""
actor_policies=""
for i in "${!subjects[@]}"; do
  name=${subjects[$i]}
  actor_rules+="
      { id: \"$name puts its own\", permission: \"allow\", flows: [\"ingress\"], messages: [\"put\"],
        key_exprs: [\"tennis/*/transitions/${owned[$i]}\", \"tennis/*/summaries/${owned[$i]}\"] },"
  actor_subjects+="
      { id: \"$name\", cert_common_names: [\"$name\"] },"
  actor_policies+="
      { rules: [\"$name puts its own\"], subjects: [\"$name\"] },"
done

cat > "$dir/router.json5" << EOF
// The router every process connects to: mutual TLS (only certificates of this CA get in) and
// access control by certificate common name (default deny). Made by launch/zenoh/secure.sh.
{
  mode: "router",
  listen: { endpoints: ["$endpoint"] },
  connect: { endpoints: [] },
  scouting: { multicast: { enabled: false }, gossip: { enabled: false } },
  transport: { link: { tls: {
    root_ca_certificate: "$dir/ca.pem",
    enable_mtls: true,
    listen_private_key: "$dir/router-key.pem",
    listen_certificate: "$dir/router.pem",
  } } },
  access_control: {
    enabled: true,
    default_permission: "deny",
    rules: [
      { id: "learner publishes", permission: "allow", flows: ["ingress"], messages: ["put"],
        key_exprs: ["tennis/*/weights", "tennis/*/league/*", "tennis/*/flow", "tennis/*/flow/*",
                    "tennis/*/status/learner"] },
      { id: "learner serves weights", permission: "allow", flows: ["ingress"],
        messages: ["declare_queryable", "reply"],
        key_exprs: ["tennis/*/weights", "tennis/*/league/*"] },
      { id: "learner collects", permission: "allow", flows: ["ingress"],
        messages: ["declare_subscriber"],
        key_exprs: ["tennis/*/transitions/*", "tennis/*/summaries/*"] },
      { id: "learner receives", permission: "allow", flows: ["egress"],
        messages: ["put", "declare_subscriber"],
        key_exprs: ["tennis/*/transitions/*", "tennis/*/summaries/*", "tennis/*/weights",
                    "tennis/*/flow", "tennis/*/flow/*", "tennis/*/status/learner"] },
      { id: "learner is asked", permission: "allow", flows: ["egress"], messages: ["query"],
        key_exprs: ["tennis/*/weights", "tennis/*/league/*"] },
      { id: "followers follow", permission: "allow", flows: ["ingress"],
        messages: ["declare_subscriber", "query"],
        key_exprs: ["tennis/*/weights", "tennis/*/league/*", "tennis/*/flow", "tennis/*/flow/*",
                    "tennis/*/status/learner"] },
      { id: "followers receive", permission: "allow", flows: ["egress"],
        messages: ["put", "reply", "declare_queryable"],
        key_exprs: ["tennis/*/weights", "tennis/*/league/*", "tennis/*/flow", "tennis/*/flow/*",
                    "tennis/*/status/learner"] },
      { id: "actors see the learner subscribed", permission: "allow", flows: ["egress"],
        messages: ["declare_subscriber"],
        key_exprs: ["tennis/*/transitions/*", "tennis/*/summaries/*"] },$actor_rules
    ],
    subjects: [
      { id: "learner", cert_common_names: ["learner"] },
      { id: "evaluator", cert_common_names: ["evaluator"] },$actor_subjects
    ],
    policies: [
      { rules: ["learner publishes", "learner serves weights", "learner collects",
                "learner receives", "learner is asked"], subjects: ["learner"] },
      { rules: ["followers follow", "followers receive"], subjects: ["evaluator", $(quoted "${subjects[@]}")] },
      { rules: ["actors see the learner subscribed"], subjects: [$(quoted "${subjects[@]}")] },$actor_policies
    ],
  },
}
EOF
if [ -n "$hosts_mode" ]; then what="${#actors[@]} host router(s)"; else what="${#actors[@]} actor(s)"; fi
echo "wrote a CA, certificates and configurations for router, learner, evaluator and $what into $dir"
