#!/usr/bin/env bash
# Stable-Baselines3 on the Python package, in a virtualenv of its own (torch's wheel is large, so
# this is not part of the test command): `pip install ./python stable-baselines3 sb3-contrib`
# (packages from PyPI only; the virtualenv is kept in the user's cache and reused), then
# python/examples/sb3_algorithms.py (SB3's checker, DQN and PPO on the permissive rule,
# MaskablePPO with masks, the strict rule raising). Extra arguments go to the script.
set -euo pipefail
cd "$(dirname "$0")/.."
venv="${XDG_CACHE_HOME:-$HOME/.cache}/tennis-rl/sb3-venv"
[ -x "$venv/bin/python" ] || python3 -m venv "$venv"
"$venv/bin/pip" install --quiet "stable-baselines3>=2.3" "sb3-contrib>=2.3" ./python
OPENBLAS_NUM_THREADS=1 "$venv/bin/python" python/examples/sb3_algorithms.py "$@"
