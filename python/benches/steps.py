"""Steps per second of the Python package on one core, beside the Rust simulator's own rate
measured in the same run (random matches played to their end in Rust, no observations, as
`cargo bench -p tennis-sim` does): `TennisEnv` driven by a Python loop, and `TennisVecEnv` at
n = 1, 64, 1024 and 4096 matches per call, timing the `step` calls alone (the random valid actions
are drawn by NumPy between them, outside the clock). The paper's own Python environment runs at
about 15 thousand steps per second. Usage: python steps.py [--seconds S]"""

import os

# One core: NumPy's BLAS threads would otherwise spin on the other.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

import tennis_rl  # noqa: E402
from tennis_rl import _core  # noqa: E402

PAPER_ENVIRONMENT_STEPS_PER_SECOND = 15_000


def rust_simulator(seconds):
    steps, matches, started = 0, 0, time.perf_counter()
    while time.perf_counter() - started < seconds:
        steps += _core.rust_random_rates(0.5, 200, seed=matches)[3]
        matches += 200
    return steps / (time.perf_counter() - started)


def single(seconds):
    env = tennis_rl.TennisEnv(skill=0.5)
    rng = np.random.default_rng(0)
    _, info = env.reset(seed=0)
    steps, started = 0, time.perf_counter()
    while time.perf_counter() - started < seconds:
        for _ in range(1000):
            valid = np.flatnonzero(info["action_mask"])
            _, _, terminated, truncated, info = env.step(int(valid[rng.integers(len(valid))]))
            if terminated or truncated:
                _, info = env.reset()
        steps += 1000
    return steps / (time.perf_counter() - started)


def vectorised(n, seconds, copy):
    env = tennis_rl.TennisVecEnv(n, skill=0.5, copy=copy)
    rng = np.random.default_rng(0)
    _, info = env.reset(seed=0)
    steps, stepping, started = 0, 0.0, time.perf_counter()
    while time.perf_counter() - started < seconds:
        actions = (rng.random((n, 10)) * info["action_mask"]).argmax(axis=1)
        before = time.perf_counter()
        _, _, _, _, info = env.step(actions)
        stepping += time.perf_counter() - before
        steps += n
    return steps / stepping


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--seconds", type=float, default=3.0)
    args = parser.parse_args()
    rust = rust_simulator(args.seconds)
    one = single(args.seconds)
    print(f"Rust simulator (random policy, one core): {rust / 1e6:.1f} M steps per second")
    print(f"TennisEnv, Python loop: {one / 1e6:.3f} M steps per second "
          f"({one / PAPER_ENVIRONMENT_STEPS_PER_SECOND:.1f}x the paper's environment's ~15,000)")
    print("| n | copy=True, M steps/s | against Rust | copy=False, M steps/s | against Rust |")
    print("|---|---|---|---|---|")
    for n in (1, 64, 1024, 4096):
        copied = vectorised(n, args.seconds, copy=True)
        shared = vectorised(n, args.seconds, copy=False)
        print(f"| {n} | {copied / 1e6:.2f} | {copied / rust:.2f} | {shared / 1e6:.2f} | "
              f"{shared / rust:.2f} |")


if __name__ == "__main__":
    main()
