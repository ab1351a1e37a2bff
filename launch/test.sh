#!/usr/bin/env bash
# The test command: installs libtorch if it is missing (once, into a per-user cache), then builds
# the binaries (the end-to-end tests in tests/ start them) and runs the whole test suite in
# release mode. Extra arguments go to `cargo test`.
set -euo pipefail
cd "$(dirname "$0")/.."
source launch/env.sh
cargo build --release --workspace --bins
cargo test --release --workspace "$@"
