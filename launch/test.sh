#!/usr/bin/env bash
# The test command: installs libtorch if it is missing (once, into a per-user cache), then builds
# the binaries (the end-to-end tests in tests/ start them) and runs the whole test suite in
# release mode. Extra arguments go to `cargo test`.
set -euo pipefail
cd "$(dirname "$0")/.."
source launch/env.sh
# The report page test renders it in headless Chromium: Debian's package, installed once where
# this runs as root with apt; elsewhere that test says it was skipped. The security test makes its
# certificates with openssl.
debian_package chromium chromium || echo "no chromium: the report page test will be skipped"
debian_package openssl openssl || { echo "error: the security test needs openssl" >&2; exit 1; }
cargo build --release --workspace --bins
cargo test --release --workspace "$@"
# The Python package (python/): built into a fresh virtualenv and tested there.
launch/python_test.sh
