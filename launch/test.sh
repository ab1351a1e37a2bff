#!/usr/bin/env bash
# The test command: installs libtorch if it is missing (once, into a per-user cache), then builds
# and runs the whole test suite in release mode. Extra arguments go to `cargo test`.
set -euo pipefail
cd "$(dirname "$0")/.."
source launch/env.sh
cargo test --release --workspace "$@"
