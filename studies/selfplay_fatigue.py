#!/usr/bin/env python3
"""A learned best response against a self-playing agent, sampled, in the game with fatigue or
without it (docs/results/selfplay.md, "Fatigue"): on the same match seeds, RESPONDER in the
agent's seat against AGENT in the opponent's seat, and AGENT against itself, both greedy at skill
0.5; each one's match-win (95% Wilson interval) and the paired difference (95% normal interval).
At equal skill the two seats differ only by the first serve, so the agent against itself is the
game's value for that pair; where the responder was trained against the agent (`tennis-learner
local --opponent-checkpoint AGENT`), its gain over that is a lower bound on the agent's
exploitability in that game: what one learned reply takes from it, not what the best one would.
Needs the Python package (`pip install ./python`).

    python studies/selfplay_fatigue.py RESPONDER AGENT [--fatigue on|off] [--matches 2000] [--seed 4240]
"""
import argparse
import math

import tennis_rl
from study_kit import wilson


def play(agent_seat, opponent_seat, fatigue: bool, seed: int) -> int:
    """One match to its end; 1 where the agent's seat won."""
    env = tennis_rl.TennisEnv(skill=0.5, reward="points", fatigue=fatigue, opponent=opponent_seat)
    observation, info = env.reset(seed=seed)
    while True:
        action = agent_seat.act(observation, info["action_mask"])
        observation, _, terminated, truncated, info = env.step(action)
        if terminated or truncated:
            return int(info["winner"] == 1)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("responder")
    parser.add_argument("agent")
    parser.add_argument("--fatigue", choices=["on", "off"], default="on")
    parser.add_argument("--matches", type=int, default=2000)
    parser.add_argument("--seed", type=int, default=4240)
    args = parser.parse_args()
    if args.matches < 2:
        parser.error(f"--matches {args.matches}: at least 2")
    responder, agent = tennis_rl.load_policy(args.responder), tennis_rl.load_policy(args.agent)
    fatigue = args.fatigue == "on"
    seeds = range(args.seed, args.seed + args.matches)
    reply = [play(responder, agent, fatigue, s) for s in seeds]
    itself = [play(agent, agent, fatigue, s) for s in seeds]
    n = args.matches
    gains = [a - b for a, b in zip(reply, itself)]
    mean = sum(gains) / n
    sd = math.sqrt(sum((g - mean) ** 2 for g in gains) / (n - 1))
    half = 1.96 * sd / math.sqrt(n)
    print(f"{args.responder} against {args.agent}: skill 0.5, fatigue {args.fatigue}, {n} matches "
          f"on seeds {args.seed}-{args.seed + n - 1}")
    print("| the responder against the agent (95% CI) | the agent against itself (95% CI) | "
          "the responder's gain, points (95%) |")
    print("|---|---|---|")
    rate = lambda wins: f"{wins / n:.4f} ({wilson(wins, n)[0]:.4f}-{wilson(wins, n)[1]:.4f})"
    print(f"| {rate(sum(reply))} | {rate(sum(itself))} | {100 * mean:+.2f} ± {100 * half:.2f} |")


if __name__ == "__main__":
    main()
