"""Trained agents of the Rust system, in NumPy (no torch): a checkpoint's online network loaded
from its safetensors by PyTorch name, its Q-values and greedy actions over the valid actions (the
lowest id among equals, as the Rust evaluator chooses), and the strategy predictor's answer for a
situation as a dict, the same as ``tennis-evaluator predict --json`` gives."""

from __future__ import annotations

import json
import os

import numpy as np
from safetensors.numpy import load_file

from . import _core

_SIDECAR = "checkpoint.json"
_ONLINE = "online.safetensors"
# The averaged playing network, under its name and the one it had before 2026-12-25.
_PLAYING = ("playing.safetensors", "policy.safetensors")
_DUELING_LAYERS = ("fc1", "fc2", "value_fc", "adv_fc", "value_out", "adv_out")
_PLAIN_LAYERS = ("fc1", "fc2", "out")
_ARCHITECTURES = {
    "dueling": _DUELING_LAYERS,
    "scaled_dueling": _DUELING_LAYERS,
    "point_dueling": _DUELING_LAYERS,
    "point_phase_dueling": _DUELING_LAYERS,
    "point_fatigue_dueling": _DUELING_LAYERS,
    "plain": _PLAIN_LAYERS,
}
_OBSERVATION_SCALE = np.array(_core.OBSERVATION_SCALE, dtype=np.float32)


def _relu(x: np.ndarray) -> np.ndarray:
    return np.maximum(x, 0.0)


class Policy:
    """A trained network, played greedily. ``q_values(observations)`` gives ``[n, 10]`` float32
    Q-values for observations ``[n, 18]`` (or ``[10]`` for one ``[18]``); ``act(observations)``
    the greedy valid action of each (masks from the observations unless given);
    ``predict(**situation)`` the predictor's answer as a dict."""

    def __init__(self, directory: str, architecture: str, layers: dict):
        self.directory = directory
        self.architecture = architecture
        self.name = f"dqn:{directory}"
        self._layers = layers

    def _dense(self, x: np.ndarray, layer: str) -> np.ndarray:
        weight, bias = self._layers[layer]
        return x @ weight.T + bias

    def q_values(self, observations) -> np.ndarray:
        x = np.asarray(observations, dtype=np.float32)
        one = x.ndim == 1
        x = x.reshape(-1, 18)
        if self.architecture == "scaled_dueling":
            x = x * _OBSERVATION_SCALE
        elif self.architecture.startswith("point_"):
            x = _core.point_states(np.ascontiguousarray(x), self.architecture)
        hidden = _relu(self._dense(_relu(self._dense(x, "fc1")), "fc2"))
        if self.architecture == "plain":
            q = self._dense(hidden, "out")
        else:
            value = self._dense(_relu(self._dense(hidden, "value_fc")), "value_out")
            advantage = self._dense(_relu(self._dense(hidden, "adv_fc")), "adv_out")
            q = value + (advantage - advantage.mean(axis=1, keepdims=True))
        return q[0] if one else q

    def act(self, observations, action_mask=None) -> np.ndarray:
        """The greedy valid action of each observation (an int, for one observation)."""
        x = np.asarray(observations, dtype=np.float32)
        one = x.ndim == 1
        x = np.ascontiguousarray(x.reshape(-1, 18))
        masks = (
            _core.observation_masks(x)
            if action_mask is None
            else np.asarray(action_mask, dtype=bool).reshape(-1, 10)
        )
        q = np.where(masks, self.q_values(x), -np.inf)
        actions = q.argmax(axis=1)
        return int(actions[0]) if one else actions

    def _playing_actions(self, fatigue: float, best_of: int) -> list[int]:
        """The network's greedy choice in each of the agent's states of the point game at every
        score of a match (both fatigues at ``fatigue``), as ``_core.playing_match_win`` reads
        them."""
        observations = _core.playing_observations(fatigue, best_of)
        return [int(a) for a in self.act(observations)]

    def exploitability(self, skill: float, fatigue: float = 1.0, best_of: int = 3) -> dict:
        """Against a playing opponent (fatigue off, the exact point game at every score): this
        network's greedy choices against their own exact best response, beside the equilibrium:
        ``{"match_win", "equilibrium", "exploitability"}``."""
        against_best, equilibrium = _core.playing_match_win(
            skill, self._playing_actions(fatigue, best_of), "best-response", best_of)
        return {"match_win": against_best, "equilibrium": equilibrium,
                "exploitability": equilibrium - against_best}

    def exact_match_win(self, skill: float, opponent: str, fatigue: float = 1.0,
                        best_of: int = 3) -> float:
        """This network's greedy choices against a playing style, exactly (fatigue off, the
        point game at every score): no sampling noise."""
        value, _ = _core.playing_match_win(
            skill, self._playing_actions(fatigue, best_of), opponent, best_of)
        return value

    def game_match_win(self, skill: float, matches: int = 4000, seed: int = 9001,
                       best_of: int = 3) -> dict:
        """This network's match-win in the game as played (fatigue on, the paper's opponent), read
        on ``matches`` matches by the game's values as a control variate (the fatigue-free
        ``exact_match_win``'s counterpart for the game with fatigue; the values solved once by
        ``tennis_rl.solve_game_values``): ``{"match_win", "half_width", "counted"}``."""
        match_win, half_width, counted = _core.game_match_win(
            skill, self.act, matches=matches, seed=seed, best_of=best_of)
        return {"match_win": match_win, "half_width": half_width, "counted": counted}

    def predict(self, opponent: str = "paper", **situation) -> dict:
        """The predictor's answer for a situation, given by the names of ``tennis-evaluator
        predict``'s flags (``score="40-30"``, ``rally=2``, ``at_net=True``, ``skill=0.9``...),
        against ``opponent`` (``"paper"`` or a style: the exact values are the best response's)."""
        spec = json.dumps(situation)
        values = self.q_values(_core.situation_observation(spec, opponent))
        return json.loads(_core.predict(spec, self.name, [float(v) for v in values], opponent))


def load_policy(path: str) -> Policy:
    """The network a checkpoint plays with: from its directory, ``playing.safetensors`` where the
    run averaged the online weights, else ``online.safetensors``; or the network file named."""
    path = os.fspath(path)
    if not os.path.exists(path):
        raise FileNotFoundError(f"checkpoint {path}: does not exist")
    # As the Rust evaluator names it: the directory given, or the file's parent.
    directory = path if os.path.isdir(path) else os.path.dirname(path)
    sidecar_path = os.path.join(directory, _SIDECAR)
    try:
        with open(sidecar_path) as sidecar:
            architecture = json.load(sidecar)["architecture"]
    except (OSError, ValueError, KeyError) as error:
        raise ValueError(f"checkpoint {directory}: no readable {_SIDECAR} ({error})") from None
    if architecture not in _ARCHITECTURES:
        raise ValueError(f"checkpoint {directory}: unknown architecture {architecture!r}")
    if os.path.isdir(path):
        averaged = [os.path.join(directory, name) for name in _PLAYING]
        network = next(filter(os.path.isfile, averaged), os.path.join(directory, _ONLINE))
    else:
        network = path
    tensors = load_file(network)
    layers = {}
    for layer in _ARCHITECTURES[architecture]:
        try:
            weight, bias = tensors[f"{layer}.weight"], tensors[f"{layer}.bias"]
        except KeyError as missing:
            raise ValueError(f"checkpoint {directory}: {os.path.basename(network)} has no {missing}") from None
        layers[layer] = (weight.astype(np.float32), bias.astype(np.float32))
    policy = Policy(directory, architecture, layers)
    try:
        policy.q_values(np.zeros(18, dtype=np.float32))
    except ValueError:
        raise ValueError(f"checkpoint {directory}: its layers' shapes do not fit a {architecture} network") from None
    return policy


def predict(policy: str | Policy = "point-optimum", opponent: str = "paper", **situation) -> dict:
    """The predictor's answer for a situation as a dict (the fields of ``tennis-evaluator predict
    --json``): ``policy`` is ``"point-optimum"`` (``"oracle"``, its old name, still works),
    ``"random"`` (a generator seeded 0) or a loaded ``Policy``; the situation by the flags' names (``returning=True``, ``score="30-40"``,
    ``games="5-4"``, ``rally=3``, ``at_net=True``, ``depth="deep"``, ``fatigue=0.8``,
    ``opponent_fatigue=0.9``, ``skill=0.9``, ``opponent_at_net=True``) against ``opponent``
    (``"paper"``, or a style with a table: ``"baseliner"``, ``"net-rusher"``, ...)."""
    if isinstance(policy, Policy):
        return policy.predict(opponent=opponent, **situation)
    return json.loads(_core.predict(json.dumps(situation), policy, None, opponent))
