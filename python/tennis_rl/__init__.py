"""tennis_rl: the tennis-rl match simulator as a Gymnasium environment.

`TennisEnv` is one match as an episode (the paper's environment: full scoring, ten tactical
actions in three phases, fatigue, opponent skill), `TennisVecEnv` steps many matches in Rust per
call with NumPy arrays in and out, and the exact tools give the optimum's action, every action's
exact regret and the exact point and match win probabilities. ``load_policy`` loads a trained
agent of the Rust system in NumPy; ``predict`` is the strategy predictor. Registered as
``TennisRL-v0``.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from . import _core
from ._core import (
    action_regrets,
    exact_match_win,
    exact_point_win,
    oracle_action,
    solve_game_values,
)
from .policy import Policy, load_policy, predict

__all__ = [
    "ACTION_NAMES",
    "FEATURES",
    "Policy",
    "TennisEnv",
    "TennisVecEnv",
    "action_regrets",
    "exact_match_win",
    "exact_point_win",
    "load_policy",
    "oracle_action",
    "predict",
    "solve_game_values",
]

ACTION_NAMES: list[str] = list(_core.ACTION_NAMES)
# Tiebreak points and rally lengths are unbounded by the rules; no match plays more shots than
# the safety cap on agent shots.
_SHOT_CAP = 200_000
# The observation's features by name, in place order (`FEATURES["rally_length"]` is its place).
FEATURES: dict[str, int] = {name: place for place, name in enumerate(_core.FEATURE_NAMES)}
_OBSERVATION_HIGH = np.array(
    [_SHOT_CAP if bound is None else bound for bound in _core.FEATURE_BOUNDS], dtype=np.float32
)


def _observation_space() -> spaces.Box:
    return spaces.Box(low=0.0, high=_OBSERVATION_HIGH, shape=(18,), dtype=np.float32)


_SERVE_MASK = np.array([1, 1, 1, 0, 0, 0, 0, 0, 0, 0], dtype=np.int8)


class PhaseActions(spaces.Discrete):
    """``Discrete(10)`` whose ``sample()`` draws among the actions valid in the match's current
    phase (an explicit ``mask`` or ``probability`` is used as given), so that generic code that
    samples the action space plays legal shots.

    One exception, for code that seeds the space at the start of an episode and samples before it
    resets the environment (Gymnasium's ``check_env`` does): the first sample after ``seed()``
    draws among the serve actions, the actions valid at the start of every match."""

    def __init__(self, valid_now, seed=None):
        super().__init__(10, seed=seed)
        self._valid_now = valid_now
        self._just_seeded = False

    def seed(self, seed=None):
        self._just_seeded = True
        return super().seed(seed)

    def sample(self, mask=None, probability=None):
        if mask is None and probability is None:
            mask = _SERVE_MASK if self._just_seeded else self._valid_now().astype(np.int8)
        self._just_seeded = False
        return super().sample(mask=mask, probability=probability)


class TennisEnv(gym.Env):
    """One match against an opponent of ``skill``; each step is one agent shot.

    ``info["action_mask"]`` (int8, 10) marks the actions valid in the current phase (serve,
    return or rally), as maskable algorithms expect (and ``action_masks()``);
    ``action_space.sample()`` draws a valid one. An action of another phase raises
    ``ValueError`` (``invalid_action="raise"``, the default), or, with
    ``invalid_action="neutral"`` (for algorithms that know no masks), plays the phase's neutral
    shot instead (serve kick to the body, neutral return, neutral rally ball) and sets
    ``info["invalid_action"]``.
    ``reward`` is ``"paper"`` (the paper's shaped reward), ``"points"`` (+1/-1 per point) or
    ``"match"`` (+1/-1 at the end). ``max_steps=None`` plays every match to its end.
    ``opponent`` is ``"paper"`` (the paper's scripted opponent) or a playing style
    (``"baseliner"``, ``"net-rusher"``, ``"counterpuncher"``, ``"big-server"``, ``"adaptive"``), which strikes in
    turn with the agent (docs/simulator.md); or a player of your own in the opponent's seat: a
    loaded ``Policy`` (a checkpoint, played greedily) or any callable ``(observation, mask) ->
    action id`` given the observation from the opponent's seat (the same 18 features, its own
    first) and its valid actions. An error it raises, or an action its phase does not allow, is
    raised from ``step`` (the match must then be reset).
    """

    metadata = {"render_modes": []}

    def __init__(
        self,
        skill: float = 0.5,
        reward: str = "paper",
        fatigue: bool = True,
        best_of: int = 3,
        max_steps: int | None = None,
        invalid_action: str = "raise",
        opponent="paper",
    ):
        super().__init__()
        if isinstance(opponent, str):
            chooser = None
        elif isinstance(opponent, Policy):
            chooser = opponent.act
        elif callable(opponent):
            chooser = opponent
        else:
            raise TypeError(f"opponent {opponent!r}: give a style's name, a Policy or a callable")
        self._core = _core.Core(
            skill, reward, fatigue, best_of, max_steps, invalid_action,
            opponent if chooser is None else "paper", chooser,
        )
        self.skill = skill
        self.observation_space = _observation_space()
        self.action_space = PhaseActions(self.action_masks)
        self._over = True

    def _info(self, point_winner: int = 0, invalid_action: bool = False) -> dict:
        sets, games, winner = self._core.score()
        return {
            "action_mask": np.array(self._core.action_mask(), dtype=np.int8),
            "phase": self._core.phase(),
            "point_winner": point_winner,
            "invalid_action": invalid_action,
            "sets": sets,
            "games": games,
            "winner": winner,
        }

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        if seed is not None and seed < 0:
            raise ValueError(f"seed {seed} must be non-negative")
        observation = np.array(self._core.reset(seed), dtype=np.float32)
        self._over = False
        return observation, self._info()

    def step(self, action):
        if self._over:
            raise RuntimeError("the match is over (or was never started): call reset() first")
        observation, reward, terminated, truncated, point_winner, replaced = self._core.step(
            int(action)
        )
        self._over = terminated or truncated
        return (
            np.array(observation, dtype=np.float32),
            float(reward),
            bool(terminated),
            bool(truncated),
            self._info(point_winner, replaced),
        )

    def action_masks(self) -> np.ndarray:
        """The valid actions now (the name sb3-contrib's maskable algorithms look for)."""
        return np.array(self._core.action_mask(), dtype=bool)

    def oracle_action(self, observation) -> int:
        """The exact optimum's action for ``observation`` against this environment's opponent."""
        return oracle_action(np.asarray(observation, dtype=np.float32).tolist(), self.skill)

    def action_regrets(self, observation) -> np.ndarray:
        """Each action's exact regret for ``observation`` against this environment's opponent
        (point-win probability given up against the optimum's action; NaN where invalid)."""
        return np.array(action_regrets(np.asarray(observation, dtype=np.float32).tolist(), self.skill))


class TennisVecEnv(gym.vector.VectorEnv):
    """``n`` matches stepped together in Rust, as a Gymnasium ``VectorEnv``: ``step(actions)``
    takes an int array of ``n`` actions and returns arrays (observations ``[n, 18]``, rewards,
    terminated, truncated) and infos as Gymnasium's dict of arrays, each key ``k`` with its mask
    ``_k`` (the sub-environments that have it).

    Same-step autoreset (``metadata["autoreset_mode"]``): a match that ends is replaced at once by
    the next match of the sequence; the returned observation is the new match's, and
    ``infos["final_obs"]`` holds the finished one's last observation where ``infos["_final_obs"]``
    is set (``infos["done_winner"]``: 1 the agent won, -1 lost). ``infos["action_mask"]`` is
    ``[n, 10]``; ``invalid_action`` is as for ``TennisEnv`` (``infos["invalid_action"]``: where
    the rule replaced an action).

    Rust writes each step into arrays allocated once, with the GIL released while it plays. With
    ``copy=True`` (the default, as Gymnasium's own vector envs) every step returns fresh copies of
    them; with ``copy=False`` it returns the arrays themselves, which the next ``step`` or
    ``reset`` overwrites (the fastest route, for code that consumes a step before the next).
    """

    metadata = {"autoreset_mode": gym.vector.AutoresetMode.SAME_STEP, "render_modes": []}

    def __init__(
        self,
        n: int,
        skill: float = 0.5,
        reward: str = "paper",
        fatigue: bool = True,
        best_of: int = 3,
        max_steps: int | None = None,
        invalid_action: str = "raise",
        copy: bool = True,
        opponent: str = "paper",
    ):
        self._core = _core.VecCore(
            n, skill, reward, fatigue, best_of, max_steps, invalid_action, opponent
        )
        self.num_envs = n
        self.copy = copy
        self.single_observation_space = _observation_space()
        self.single_action_space = spaces.Discrete(10)
        self.observation_space = gym.vector.utils.batch_space(self.single_observation_space, n)
        self.action_space = gym.vector.utils.batch_space(self.single_action_space, n)
        self._everywhere = np.ones(n, dtype=bool)
        self._observations = np.zeros((n, 18), dtype=np.float32)
        self._rewards = np.zeros(n, dtype=np.float64)
        self._terminated = np.zeros(n, dtype=bool)
        self._truncated = np.zeros(n, dtype=bool)
        self._final = np.zeros((n, 18), dtype=np.float32)
        self._winners = np.zeros(n, dtype=np.int8)
        self._masks = np.zeros((n, 10), dtype=bool)
        self._replaced = np.zeros(n, dtype=bool)
        self._ended = np.zeros(n, dtype=bool)

    def _out(self, array: np.ndarray) -> np.ndarray:
        return array.copy() if self.copy else array

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """Starts the sequence of matches ``seed`` (0 when none is given) in every slot."""
        seed = 0 if seed is None else seed
        if seed < 0:
            raise ValueError(f"seed {seed} must be non-negative")
        self._core.reset_into(seed, self._observations, self._masks, self._final)
        return self._out(self._observations), {
            "action_mask": self._out(self._masks),
            "_action_mask": self._everywhere,
        }

    def step(self, actions):
        actions = np.ascontiguousarray(actions, dtype=np.int64)
        self._core.step_into(
            actions,
            self._observations,
            self._rewards,
            self._terminated,
            self._truncated,
            self._final,
            self._winners,
            self._masks,
            self._replaced,
        )
        np.logical_or(self._terminated, self._truncated, out=self._ended)
        ended = self._out(self._ended)
        infos = {
            "action_mask": self._out(self._masks),
            "_action_mask": self._everywhere,
            "invalid_action": self._out(self._replaced),
            "_invalid_action": self._everywhere,
            "final_obs": self._out(self._final),
            "_final_obs": ended,
            "done_winner": self._out(self._winners),
            "_done_winner": ended,
        }
        return (
            self._out(self._observations),
            self._out(self._rewards),
            self._out(self._terminated),
            self._out(self._truncated),
            infos,
        )


gym.register(id="TennisRL-v0", entry_point="tennis_rl:TennisEnv")
