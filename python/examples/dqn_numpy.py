"""A CleanRL-style DQN in one file, NumPy only (no torch): an MLP 18 -> 64 -> 10, a replay
buffer, epsilon-greedy over the valid actions, a target network, Adam, the Huber loss, targets
from the next state's valid actions. It shows the environment trains end to end with a standard
algorithm; it is not the project's learner. Usage: python dqn_numpy.py [--steps N] [--seed S]"""

import argparse

import gymnasium as gym
import numpy as np

import tennis_rl  # noqa: F401  (registers TennisRL-v0)


class MLP:
    def __init__(self, rng, sizes=(18, 64, 10)):
        self.params = []
        for fan_in, fan_out in zip(sizes[:-1], sizes[1:]):
            bound = 1 / np.sqrt(fan_in)
            self.params += [rng.uniform(-bound, bound, (fan_in, fan_out)), np.zeros(fan_out)]

    def forward(self, x):
        w1, b1, w2, b2 = self.params
        h = np.maximum(x @ w1 + b1, 0)
        return h @ w2 + b2, h

    def gradients(self, x, h, dq):
        w1, _, w2, _ = self.params
        dh = (dq @ w2.T) * (h > 0)
        return [x.T @ dh, dh.sum(0), h.T @ dq, dq.sum(0)]


def masked_argmax(q, mask):
    return np.where(mask.astype(bool), q, -np.inf).argmax(axis=-1)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--steps", type=int, default=5000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--skill", type=float, default=0.9)
    args = parser.parse_args()
    rng = np.random.default_rng(args.seed)
    env = gym.make("TennisRL-v0", skill=args.skill, reward="points")
    scale = np.array([0.25, 0.25, 1 / 6, 1 / 6, 0.5, 0.5] + [1] * 8 + [0.125, 0.5, 0.5, 0.5])
    online, target = MLP(rng), MLP(rng)
    target.params = [p.copy() for p in online.params]
    moments = [[np.zeros_like(p), np.zeros_like(p)] for p in online.params]
    capacity, batch, gamma, lr = 20000, 64, 0.99, 1e-3
    buffer = {
        "obs": np.zeros((capacity, 18)), "action": np.zeros(capacity, dtype=np.int64),
        "reward": np.zeros(capacity), "next": np.zeros((capacity, 18)),
        "next_mask": np.zeros((capacity, 10)), "done": np.zeros(capacity),
    }
    observation, info = env.reset(seed=args.seed)
    returns, episode_return, losses, t = [], 0.0, [], 0
    for step in range(args.steps):
        epsilon = max(0.05, 1 - step / (0.5 * args.steps))
        mask = info["action_mask"]
        if rng.random() < epsilon:
            action = int(rng.choice(np.flatnonzero(mask)))
        else:
            action = int(masked_argmax(online.forward(observation * scale)[0], mask))
        next_observation, reward, terminated, truncated, info = env.step(action)
        i = step % capacity
        buffer["obs"][i], buffer["action"][i], buffer["reward"][i] = observation * scale, action, reward
        buffer["next"][i], buffer["next_mask"][i] = next_observation * scale, info["action_mask"]
        buffer["done"][i] = float(terminated)
        episode_return += reward
        observation = next_observation
        if terminated or truncated:
            returns.append(episode_return)
            episode_return = 0.0
            observation, info = env.reset()
        if step >= 500:
            rows = rng.integers(0, min(step + 1, capacity), batch)
            q, h = online.forward(buffer["obs"][rows])
            next_q = target.forward(buffer["next"][rows])[0]
            chosen = masked_argmax(online.forward(buffer["next"][rows])[0], buffer["next_mask"][rows])
            targets = buffer["reward"][rows] + gamma * (1 - buffer["done"][rows]) * next_q[np.arange(batch), chosen]
            error = q[np.arange(batch), buffer["action"][rows]] - targets
            losses.append(float(np.mean(np.where(np.abs(error) < 1, 0.5 * error**2, np.abs(error) - 0.5))))
            dq = np.zeros_like(q)
            dq[np.arange(batch), buffer["action"][rows]] = np.clip(error, -1, 1) / batch
            t += 1
            for p, g, m in zip(online.params, online.gradients(buffer["obs"][rows], h, dq), moments):
                m[0] = 0.9 * m[0] + 0.1 * g
                m[1] = 0.999 * m[1] + 0.001 * g * g
                p -= lr * (m[0] / (1 - 0.9**t)) / (np.sqrt(m[1] / (1 - 0.999**t)) + 1e-8)
            if step % 500 == 0:
                target.params = [p.copy() for p in online.params]
    print(f"steps {args.steps}, matches {len(returns)}, mean return of the last 5 "
          f"{np.mean(returns[-5:]) if returns else float('nan'):.2f}, mean loss {np.mean(losses):.4f}")
    assert np.isfinite(np.mean(losses)), "the loss diverged"


if __name__ == "__main__":
    main()
