"""Stable-Baselines3 on `TennisEnv`, as its users run it: SB3's own environment checker, DQN and
PPO (no action masks) on the permissive rule `invalid_action="neutral"`, sb3-contrib's
MaskablePPO on the strict rule with the env's `action_masks()`, and the strict rule raising
under plain DQN as documented. Each trained agent then plays greedy matches against the random
policy's and the optimum's exact match-win for scale (learning over a few thousand steps is not the claim: the run
is). Usage: python sb3_algorithms.py [--steps N] [--matches M]; run by studies/python_sb3.sh."""

import argparse
import time

from sb3_contrib import MaskablePPO
from stable_baselines3 import DQN, PPO
from stable_baselines3.common.env_checker import check_env

import tennis_rl

SKILL = 0.9


def win_rate(model, matches, masked, seed):
    env = tennis_rl.TennisEnv(skill=SKILL, invalid_action="raise" if masked else "neutral")
    wins = 0
    for k in range(matches):
        observation, info = env.reset(seed=seed + k)
        done = False
        while not done:
            if masked:
                action, _ = model.predict(observation, deterministic=True, action_masks=env.action_masks())
            else:
                action, _ = model.predict(observation, deterministic=True)
            observation, _, terminated, truncated, info = env.step(int(action))
            done = terminated or truncated
        wins += info["winner"] == 1
    return wins / matches


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--steps", type=int, default=5000)
    parser.add_argument("--matches", type=int, default=100)
    args = parser.parse_args()
    check_env(tennis_rl.TennisEnv(skill=SKILL, invalid_action="neutral"))
    print("stable_baselines3.common.env_checker.check_env: passed (invalid_action='neutral')")
    print(f"exact match-win at skill {SKILL} (fatigue off): random policy "
          f"{tennis_rl.exact_match_win(SKILL, policy='random'):.3f}, optimum "
          f"{tennis_rl.exact_match_win(SKILL):.3f}")
    runs = [
        ("DQN", lambda env: DQN("MlpPolicy", env, learning_starts=1000, seed=1, verbose=0), False),
        ("PPO", lambda env: PPO("MlpPolicy", env, n_steps=1024, seed=1, verbose=0), False),
        ("MaskablePPO", lambda env: MaskablePPO("MlpPolicy", env, n_steps=1024, seed=1, verbose=0), True),
    ]
    for name, make, masked in runs:
        rule = "raise" if masked else "neutral"
        env = tennis_rl.TennisEnv(skill=SKILL, reward="points", invalid_action=rule)
        started = time.perf_counter()
        model = make(env).learn(total_timesteps=args.steps)
        seconds = time.perf_counter() - started
        rate = win_rate(model, args.matches, masked, seed=10_000)
        half = 1.96 * (rate * (1 - rate) / args.matches) ** 0.5
        print(f"{name:<12} invalid_action={rule!r:<10} {args.steps} steps in {seconds:5.1f} s; "
              f"greedy match-win over {args.matches} matches: {rate:.3f} +- {half:.3f}")
    try:
        DQN("MlpPolicy", tennis_rl.TennisEnv(skill=SKILL), learning_starts=0, seed=1).learn(2000)
        print("strict rule under DQN: no error (unexpected)")
        raise SystemExit(1)
    except ValueError as error:
        print(f"strict rule under DQN raises as documented: ValueError: {str(error)[:110]}...")


if __name__ == "__main__":
    main()
