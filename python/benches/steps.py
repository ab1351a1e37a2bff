"""Steps per second of the Python package, measured in one run on one core: `TennisEnv` driven by
a Python loop (random valid actions), and `TennisVecEnv` stepping n matches per call (random valid
actions drawn for all of them at once with NumPy). The paper's own Python environment runs at
about 15 thousand steps per second. Usage: python steps.py [--seconds S]"""

import argparse
import time

import numpy as np

import tennis_rl

PAPER_ENVIRONMENT_STEPS_PER_SECOND = 15_000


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


def vectorised(n, seconds):
    env = tennis_rl.TennisVecEnv(n, skill=0.5)
    rng = np.random.default_rng(0)
    _, info = env.reset(seed=0)
    steps, started = 0, time.perf_counter()
    while time.perf_counter() - started < seconds:
        for _ in range(20):
            actions = (rng.random((n, 10)) * info["action_mask"]).argmax(axis=1)
            _, _, _, _, info = env.step(actions)
        steps += 20 * n
    return steps / (time.perf_counter() - started)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--seconds", type=float, default=3.0)
    args = parser.parse_args()
    one = single(args.seconds)
    print(f"TennisEnv, Python loop: {one:,.0f} steps per second "
          f"({one / PAPER_ENVIRONMENT_STEPS_PER_SECOND:.1f}x the paper's environment's ~15,000)")
    for n in (64, 1024):
        many = vectorised(n, args.seconds)
        print(f"TennisVecEnv({n}): {many:,.0f} steps per second, {many / one:.1f}x TennisEnv "
              f"in the same run ({many / PAPER_ENVIRONMENT_STEPS_PER_SECOND:.0f}x the paper's)")


if __name__ == "__main__":
    main()
