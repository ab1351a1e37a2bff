#!/usr/bin/env bash
# The test command: installs libtorch if it is missing (once, into a per-user cache), then builds
# the binaries (the end-to-end tests in tests/ start them) and runs the whole test suite in
# release mode. Extra arguments go to `cargo test`.
set -euo pipefail
cd "$(dirname "$0")/.."
source launch/env.sh
# The report page test renders it in headless Chromium: Debian's package, installed once where
# this runs as root with apt; elsewhere that test says it was skipped.
if ! command -v chromium >/dev/null && command -v apt-get >/dev/null && [ "$(id -u)" -eq 0 ]; then
  echo "installing chromium (Debian's package) for the report page test"
  { apt-get install -y --no-install-recommends chromium ||
    { apt-get update && apt-get install -y --no-install-recommends chromium; }; } >/dev/null 2>&1 ||
    echo "chromium could not be installed: the report page test will be skipped"
fi
cargo build --release --workspace --bins
cargo test --release --workspace "$@"
# The Python package (python/): built into a fresh virtualenv and tested there.
launch/python_test.sh
