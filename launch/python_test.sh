#!/usr/bin/env bash
# The Python package's tests: `pip install ./python` into a fresh virtualenv (packages from PyPI
# only), then runs its tests (Gymnasium's check_env, the trajectory against Rust, the random
# policy's rates against the Rust sweep, the exact tools, bad input; trained agents and the
# predictor against the Rust learner's checkpoint and the evaluator's answers) and a short
# CleanRL-style DQN run on it. `--bench` runs python/benches/steps.py instead of the tests.
set -euo pipefail
cd "$(dirname "$0")/.."
source launch/env.sh
# The policy tests ask the Rust learner for a checkpoint and the evaluator for its answers.
cargo build --release --quiet -p tennis-learner -p tennis-evaluator --bins
export TENNIS_RL_BINARIES="$PWD/${CARGO_TARGET_DIR:-target}/release"

venv=$(mktemp -d "${TMPDIR:-/tmp}/tennis-rl-python.XXXXXX")
trap 'rm -rf "$venv"' EXIT
python3 -m venv "$venv"
# As a Python user installs it: pip builds the wheel through the PEP 517 backend (maturin,
# fetched into pip's own build environment) and installs it with its dependencies.
"$venv/bin/pip" install --quiet "./python[test]"
if [ "${1:-}" = "--bench" ]; then
  "$venv/bin/python" python/benches/steps.py
  exit 0
fi
# From the repository root, so the tests import the installed package, not the source folder.
"$venv/bin/python" -m pytest -q -p no:cacheprovider python/tests
"$venv/bin/python" python/examples/dqn_numpy.py --steps 3000
