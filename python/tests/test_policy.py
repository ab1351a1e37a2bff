"""Trained agents in Python: a checkpoint the Rust learner makes here, loaded by `load_policy`
(NumPy), gives the Rust evaluator's Q-values and greedy actions on 10,000 observations from play,
and the predictor's dicts are the binary's `predict --json` lines (the point optimum's exactly; a
network's up to float rounding in its values). Needs the workspace's release binaries:
`TENNIS_RL_BINARIES` names their folder (launch/python_test.sh sets it)."""

import json
import os
import re
import subprocess
import tempfile

import numpy as np
import pytest

import tennis_rl
from tennis_rl import FEATURES

OBSERVATIONS = 10_000
SKILLS = (0.5, 0.7, 0.9, 1.0)
# NumPy's float32 products and libtorch's sum in different orders.
Q_TOLERANCE = 1e-5


def binary(name):
    folder = os.environ.get("TENNIS_RL_BINARIES")
    assert folder, "set TENNIS_RL_BINARIES to the folder of the release binaries (launch/python_test.sh does)"
    path = os.path.join(folder, name)
    assert os.access(path, os.X_OK), f"{path} is missing: build the workspace's binaries first"
    return path


def trained(runs, run_id, *flags):
    """The last checkpoint of a 20-match run of the strategy preset with `flags`, its updates
    starting after 1000 transitions (the actors send half the rally shots: 20 matches send about
    7000)."""
    subprocess.run(
        [binary("tennis-learner"), "local", "--preset", "strategy", "--matches", "20", "--seed", "5",
         "--learning-starts", "1000", "--runs-dir", str(runs), "--run-id", run_id, *flags],
        check=True, capture_output=True,
    )
    return str(runs / run_id / "checkpoints" / "match-00020")


@pytest.fixture(scope="module")
def checkpoint(tmp_path_factory):
    # Ending with the network that plays, so that the last checkpoint's policy is the average.
    return trained(tmp_path_factory.mktemp("runs"), "python-policy", "--final-weights", "playing")


def situation_of(observation, skill):
    """The predictor's situation for an observation from play (the inverse of the observation)."""
    value = lambda name: observation[FEATURES[name]]  # noqa: E731
    spec = {
        "returning": bool(value("agent_serving") == 0.0),
        "points": f"{int(value('agent_points'))}-{int(value('opponent_points'))}",
        "games": f"{int(value('agent_games'))}-{int(value('opponent_games'))}",
        "sets": f"{int(value('agent_sets'))}-{int(value('opponent_sets'))}",
        "rally": int(value("rally_length")),
        "at_net": bool(value("agent_position") == 2.0),
        "depth": ["short", "neutral", "deep"][int(value("ball_depth"))],
        "fatigue": float(value("agent_fatigue")),
        "opponent_fatigue": float(value("opponent_fatigue")),
        "skill": skill,
    }
    return spec


@pytest.fixture(scope="module")
def situations():
    """10,000 decisions met in play (random valid actions, fatigue on), each as a situation, with
    its observation."""
    env = tennis_rl.TennisVecEnv(100, skill=0.9)
    observations, info = env.reset(seed=31)
    rng = np.random.default_rng(31)
    rows = []
    while len(rows) < OBSERVATIONS:
        rows.extend(observations)
        actions = (rng.random((100, 10)) * info["action_mask"]).argmax(axis=1)
        observations, _, _, _, info = env.step(actions)
    rows = np.array(rows[:OBSERVATIONS], dtype=np.float32)
    specs = [situation_of(row, SKILLS[i % len(SKILLS)]) for i, row in enumerate(rows)]
    return rows, specs


# The binary prices each action by the game's values where they are solved (the per-user cache),
# which the Python predictor does not: it is asked with an empty cache of the tests' own.
_EMPTY_CACHE = tempfile.TemporaryDirectory(prefix="tennis-rl-empty-cache-")


def rust_predictions(advisor, specs):
    env = dict(os.environ, TENNIS_RL_CACHE=_EMPTY_CACHE.name)
    lines = "\n".join(json.dumps(spec) for spec in specs)
    out = subprocess.run(
        [binary("tennis-evaluator"), "predict", *advisor, "--stdin", "--json"],
        input=lines, check=True, capture_output=True, text=True, env=env,
    ).stdout
    return [json.loads(line) for line in out.splitlines()]


def test_situations_from_play_are_the_observations(situations):
    rows, specs = situations
    for row, spec in zip(rows[:500], specs[:500]):
        observation = tennis_rl._core.situation_observation(json.dumps(spec))
        # The situation's own fatigue is as given (f32 of the observation's f32).
        assert np.array_equal(np.array(observation, dtype=np.float32), row), spec


def test_load_policy_gives_the_rust_evaluators_values_and_actions(checkpoint, situations):
    rows, specs = situations
    policy = tennis_rl.load_policy(checkpoint)
    # The strategy preset's: shown the point state, playing an average of the online weights.
    assert policy.architecture == "point_dueling"
    rust = rust_predictions(["--checkpoint", checkpoint], specs)
    assert len(rust) == OBSERVATIONS
    q = policy.q_values(rows)
    actions = policy.act(rows)
    ids = {name: i for i, name in enumerate(tennis_rl.ACTION_NAMES)}
    gap = 0.0
    for i, answer in enumerate(rust):
        assert actions[i] == ids[answer["recommended"]], (specs[i], answer)
        for advice in answer["actions"]:
            gap = max(gap, abs(q[i, ids[advice["action"]]] - advice["value"]))
    assert gap < Q_TOLERANCE, gap
    # One observation at a time, and through the file rather than the directory.
    assert policy.act(rows[7]) == actions[7]
    same = tennis_rl.load_policy(os.path.join(checkpoint, "playing.safetensors"))
    assert np.allclose(same.q_values(rows[:50]), q[:50], rtol=0, atol=1e-6)
    # The online network, named by its file, is another: the playing network is its average.
    online = tennis_rl.load_policy(os.path.join(checkpoint, "online.safetensors"))
    assert not np.allclose(online.q_values(rows[:50]), q[:50], rtol=0, atol=1e-6)
    # The greedy choice is the binary's even where most actions differ: not a constant policy.
    assert len(set(actions.tolist())) >= 3


@pytest.mark.parametrize("inputs", ["point-phase", "point-fatigue"])
def test_a_network_shown_more_than_the_point_gives_the_rust_evaluators_values(
        tmp_path, situations, inputs):
    rows, specs = situations
    checkpoint = trained(tmp_path, f"python-{inputs}", "--inputs", inputs)
    policy = tennis_rl.load_policy(checkpoint)
    assert policy.architecture == inputs.replace("-", "_") + "_dueling"
    rust = rust_predictions(["--checkpoint", checkpoint], specs[:2000])
    q = policy.q_values(rows[:2000])
    ids = {name: i for i, name in enumerate(tennis_rl.ACTION_NAMES)}
    gap = max(abs(q[i, ids[advice["action"]]] - advice["value"])
              for i, answer in enumerate(rust) for advice in answer["actions"])
    assert gap < Q_TOLERANCE, gap
    # What it is shown beside the point is read: the same weights shown the point state alone
    # answer otherwise (at rally shots for the phase's flag; everywhere for the fatigue shapes).
    shown = rows[:2000][:, FEATURES["rally_length"]] >= 1 if inputs == "point-phase" else slice(None)
    blind = tennis_rl.Policy(checkpoint, "point_dueling", policy._layers)
    assert not np.allclose(blind.q_values(rows[:2000][shown]), q[shown], rtol=0, atol=1e-6)
    with pytest.raises(ValueError, match="not a point network"):
        tennis_rl.Policy(checkpoint, "point_pixels", policy._layers).q_values(rows[:5])


def close(python, rust, path="answer"):
    """Equal, floats within Q_TOLERANCE (the numbers inside reason strings too)."""
    if isinstance(rust, dict):
        assert python.keys() == rust.keys(), path
        for key in rust:
            close(python[key], rust[key], f"{path}.{key}")
    elif isinstance(rust, list):
        assert len(python) == len(rust), path
        for i, (a, b) in enumerate(zip(python, rust)):
            close(a, b, f"{path}[{i}]")
    elif isinstance(rust, float):
        assert python == pytest.approx(rust, abs=Q_TOLERANCE), path
    elif isinstance(rust, str) and path.startswith("answer.reasons"):
        number = r"-?\d+\.\d+"
        assert re.sub(number, "#", python) == re.sub(number, "#", rust), path
        for a, b in zip(re.findall(number, python), re.findall(number, rust)):
            assert float(a) == pytest.approx(float(b), abs=2e-4), path
    else:
        assert python == rust, path


def test_the_predictor_dict_is_the_binarys_json(checkpoint, situations):
    _, specs = situations
    asked = specs[:300]
    for rust, spec in zip(rust_predictions(["--policy", "point-optimum"], asked), asked):
        assert tennis_rl.predict("point-optimum", **spec) == rust
        # Its old name is an alias.
        assert tennis_rl.predict("point-optimum", **spec) == rust
    policy = tennis_rl.load_policy(checkpoint)
    for rust, spec in zip(rust_predictions(["--checkpoint", checkpoint], asked), asked):
        close(policy.predict(**spec), rust)
    # The binary's first situation with the random policy: the same generator, seeded 0.
    assert tennis_rl.predict("random", **asked[0]) == rust_predictions(["--policy", "random"], asked[:1])[0]
    # Against a style: the best response to it, from either side.
    at_net = [dict(spec, opponent_at_net=True) for spec in asked[:100] if spec.get("rally", 0) > 0]
    for style in ["baseliner", "net-rusher"]:
        styled = asked[:100] + at_net
        for rust, spec in zip(rust_predictions(["--policy", "point-optimum", "--opponent", style], styled), styled):
            assert tennis_rl.predict("point-optimum", opponent=style, **spec) == rust
            assert rust["opponent"] == style
        for rust, spec in zip(rust_predictions(["--checkpoint", checkpoint, "--opponent", style], styled), styled):
            close(policy.predict(opponent=style, **spec), rust)
    with pytest.raises(ValueError, match="no exact best response"):
        tennis_rl.predict("point-optimum", opponent="adaptive")
    with pytest.raises(ValueError, match="never moves"):
        tennis_rl.predict("point-optimum", rally=3, opponent_at_net=True)


def test_bad_checkpoints_and_situations_are_clear_errors(tmp_path, checkpoint):
    with pytest.raises(FileNotFoundError, match="does not exist"):
        tennis_rl.load_policy(str(tmp_path / "nowhere"))
    with pytest.raises(ValueError, match="checkpoint.json"):
        tennis_rl.load_policy(str(tmp_path))
    with pytest.raises(ValueError, match="opponent skill 1.5"):
        tennis_rl.predict("point-optimum", skill=1.5)
    with pytest.raises(ValueError, match="unknown field"):
        tennis_rl.predict("point-optimum", scor="40-30")
    with pytest.raises(ValueError, match="policy"):
        tennis_rl.predict("greedy")
    with pytest.raises(ValueError, match="observation 0: rally length -1"):
        tennis_rl.load_policy(checkpoint).act(np.full((1, 18), -1.0, dtype=np.float32))


def test_exploitability_of_tables_at_every_score():
    observations = tennis_rl._core.playing_observations(1.0, best_of=1)
    masks = tennis_rl._core.observation_masks(observations)
    # The neutral shot of each phase everywhere: serve kick, neutral return, neutral rally ball.
    neutral = [2 if m[0] else 4 if m[3] else 7 for m in masks]
    against_best, equilibrium = tennis_rl._core.playing_match_win(0.5, neutral, best_of=1)
    assert 0.0 < against_best < equilibrium == pytest.approx(0.5, abs=1e-3)
    # Played by the score (an aggressive return when behind in games), the value changes.
    behind = [3 if m[3] and o[2] < o[3] else a for a, m, o in zip(neutral, masks, observations)]
    assert tennis_rl._core.playing_match_win(0.5, behind, best_of=1)[0] != against_best
    with pytest.raises(ValueError, match="actions for"):
        tennis_rl._core.playing_match_win(0.5, neutral[:-1], best_of=1)
    with pytest.raises(ValueError, match="phase"):
        tennis_rl._core.playing_match_win(0.5, [0] * len(neutral), best_of=1)
    with pytest.raises(ValueError, match="fixed table"):
        tennis_rl._core.playing_match_win(0.5, neutral, "adaptive", best_of=1)


def test_a_loaded_agent_has_an_exploitability_and_an_exact_value_against_a_style(checkpoint):
    agent = tennis_rl.load_policy(checkpoint)
    result = agent.exploitability(0.5)
    assert 0.0 <= result["exploitability"] == pytest.approx(result["equilibrium"] - result["match_win"])
    assert result["match_win"] <= result["equilibrium"] + 1e-12
    # Against a style it wins at most the best response's match-win, and at least what it wins
    # against its own best response.
    against_style = agent.exact_match_win(0.5, "baseliner")
    best = tennis_rl.exact_match_win(0.5, opponent="baseliner")
    assert result["match_win"] - 1e-12 <= against_style <= best + 1e-12
    with pytest.raises(ValueError, match="fixed table"):
        agent.exact_match_win(0.5, "adaptive")


def test_a_checkpoint_in_the_opponents_seat(checkpoint):
    policy = tennis_rl.load_policy(checkpoint)
    chosen = []

    def recording(observation, mask):
        chosen.append(policy.act(observation, mask))
        return chosen[-1]

    trajectories = []
    for opponent in [policy, recording]:
        env = tennis_rl.TennisEnv(skill=0.5, opponent=opponent)
        observation, info = env.reset(seed=3)
        rng = np.random.default_rng(3)
        trajectory, done = [observation], False
        while not done:
            mask = info["action_mask"].astype(bool)
            observation, reward, terminated, truncated, info = env.step(rng.choice(np.flatnonzero(mask)))
            trajectory.append(observation)
            done = terminated or truncated
        trajectories.append(np.array(trajectory))
    # The loaded policy plays greedily from the opponent's seat, as its own act() does.
    assert chosen and np.array_equal(trajectories[0], trajectories[1])


def test_a_loaded_agent_read_in_the_game_as_played_is_the_evaluators_reading(checkpoint, tmp_path):
    # The game's values solved into a cache of the test's own (best of one: seconds), then the
    # network read by them in Python and by `tennis-evaluator sweep --read` on the same matches.
    env = dict(os.environ, TENNIS_RL_CACHE=str(tmp_path))
    os.environ["TENNIS_RL_CACHE"] = str(tmp_path)
    try:
        with pytest.raises(ValueError, match="tennis-solve values"):
            tennis_rl.load_policy(checkpoint).game_match_win(0.9, matches=10, best_of=1)
        tennis_rl.solve_game_values(0.9, best_of=1)
        read = tennis_rl.load_policy(checkpoint).game_match_win(0.9, matches=200, seed=4, best_of=1)
    finally:
        del os.environ["TENNIS_RL_CACHE"]
    assert 0.0 < read["half_width"] < 0.05 and 0.0 <= read["counted"] <= 1.0
    out = subprocess.run(
        [binary("tennis-evaluator"), "sweep", "--checkpoint", checkpoint, "--skills", "0.9",
         "--matches", "2", "--read", "200", "--seed", "4", "--best-of", "1"],
        check=True, capture_output=True, text=True, env=env,
    ).stdout
    row = next(line for line in out.splitlines() if "| 200 |" in line)
    rust, rust_half = (float(x) for x in re.search(r"\| ([\d.]+) ± ([\d.]+) \|", row).groups())
    assert 100 * read["match_win"] == pytest.approx(rust, abs=1e-3)
    assert 100 * read["half_width"] == pytest.approx(rust_half, abs=1e-3)
