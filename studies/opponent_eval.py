#!/usr/bin/env python3
"""A trained agent against a playing style, sampled and beside the exact figures: its greedy
match-win over MATCHES matches (fatigue off, as the exact point game; evaluation seed of its own)
with a 95% Wilson interval, and the exact match-win of its greedy choices asked once in each state
of the point game (shown fatigue 0, as it trained), beside the exact best response to the style,
random play against it and the equilibrium. Needs the Python package (`pip install ./python`).

    python studies/opponent_eval.py CHECKPOINT --opponent baseliner --skill 0.5 [--matches 4000]
"""
import argparse
import math

import numpy as np

import tennis_rl
from study_kit import wilson


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("checkpoint")
    parser.add_argument("--opponent", required=True)
    parser.add_argument("--skill", type=float, required=True)
    parser.add_argument("--matches", type=int, default=4000)
    parser.add_argument("--seed", type=int, default=9001)
    args = parser.parse_args()
    agent = tennis_rl.load_policy(args.checkpoint)
    width = 200
    per_slot = math.ceil(args.matches / width)
    env = tennis_rl.TennisVecEnv(width, skill=args.skill, fatigue=False, reward="points",
                                 opponent=args.opponent)
    observations, infos = env.reset(seed=args.seed)
    # Every slot plays the same number of matches (counting the first finishers overall would
    # favour short matches).
    played = np.zeros(width, dtype=int)
    won = np.zeros(width, dtype=int)
    while (played < per_slot).any():
        actions = agent.act(observations, infos["action_mask"])
        observations, _, _, _, infos = env.step(actions)
        counted = infos["_final_obs"] & (played < per_slot)
        won += counted & (infos["done_winner"] == 1)
        played += counted
    wins, finished = int(won.sum()), int(played.sum())
    low, high = wilson(wins, finished)
    def exact(policy: str) -> float:
        try:
            return tennis_rl.exact_match_win(args.skill, policy=policy, opponent=args.opponent)
        except ValueError:  # the adaptive opponent has no fixed policy, so no exact values
            return math.nan

    best, rand, eq = exact("point-optimum"), exact("random"), exact("equilibrium")
    try:  # the agent's own greedy choices against the style, exactly (fatigue shown: 0)
        agent_exact = agent.exact_match_win(args.skill, args.opponent, fatigue=0.0)
    except ValueError:
        agent_exact = math.nan
    print(f"{args.checkpoint} against {args.opponent} at skill {args.skill}, {finished} matches, "
          f"fatigue off, seed {args.seed}")
    print("| agent (sampled, 95% CI) | best response (exact) | gap pp | agent (exact) | exact gap pp "
          "| random play (exact) | equilibrium (exact) |")
    print("|---|---|---|---|---|---|---|")
    print(f"| {wins / finished:.4f} ({low:.4f}-{high:.4f}) | {best:.4f} | "
          f"{100 * (best - wins / finished):.2f} | {agent_exact:.4f} | "
          f"{100 * (best - agent_exact):.2f} | {rand:.4f} | {eq:.4f} |")


if __name__ == "__main__":
    main()
