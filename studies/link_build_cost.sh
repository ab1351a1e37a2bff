#!/usr/bin/env bash
# What Zenoh's QUIC transport (the secure mode's link: mutual TLS over QUIC) adds to a fresh
# build: clones this repository into a scratch directory and builds tennis-transport (Zenoh and
# everything below it) from nothing twice, with the workspace's Zenoh features as they are (TCP
# and QUIC) and with QUIC taken out, one after the other. Run it on an otherwise idle machine; it takes about 8 minutes on two cores.
set -euo pipefail
cd "$(dirname "$0")/.."
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
git clone -q . "$scratch/repo"
cd "$scratch/repo"
source launch/env.sh
cargo fetch -q
build() { # target dir
  local start end
  start=$(date +%s.%N)
  CARGO_TARGET_DIR="$scratch/$1" cargo build -q --release -p tennis-transport
  end=$(date +%s.%N)
  echo "$end - $start" | bc
}
with_quic=$(build with-quic)
sed -i 's/features = \["transport_tcp", "transport_quic"\]/features = ["transport_tcp"]/' Cargo.toml
grep -q 'features = \["transport_tcp"\] }' Cargo.toml || { echo "error: could not take QUIC out of Cargo.toml" >&2; exit 1; }
without_quic=$(build without-quic)
echo "fresh build of tennis-transport: with QUIC ${with_quic} s, without ${without_quic} s"
