"""The Python package against the Rust simulator: Gymnasium's own checker, the same trajectory
as Rust for a seed, the vectorised form against the single one, the random policy's rates against
the Rust sweep's (statistically), the exact tools, and clear errors."""

import threading

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import tennis_rl
from tennis_rl import _core


def random_valid(mask, rng):
    return int(rng.choice(np.flatnonzero(mask)))


def test_gymnasium_check_env_passes():
    check_env(tennis_rl.TennisEnv(skill=0.9), skip_render_check=True)
    check_env(gym.make("TennisRL-v0", skill=0.7, reward="points").unwrapped, skip_render_check=True)


def test_spaces_and_mask():
    env = tennis_rl.TennisEnv()
    assert env.observation_space.shape == (18,) and env.observation_space.dtype == np.float32
    assert env.action_space.n == 10
    observation, info = env.reset(seed=3)
    assert observation.dtype == np.float32 and observation.shape == (18,)
    assert env.observation_space.contains(observation)
    assert info["action_mask"].dtype == np.int8
    assert info["action_mask"].tolist() == [1, 1, 1, 0, 0, 0, 0, 0, 0, 0]  # the agent serves first
    assert info["phase"] == "serve"


def test_a_python_rollout_is_the_rust_trajectory():
    rng = np.random.default_rng(11)
    for seed, skill, mode in [(7, 0.9, "paper"), (8, 0.5, "points"), (9, 1.0, "match")]:
        env = tennis_rl.TennisEnv(skill=skill, reward=mode)
        observation, info = env.reset(seed=seed)
        observations, rewards, actions = [observation], [], []
        done = False
        while not done:
            action = random_valid(info["action_mask"], rng)
            observation, reward, terminated, truncated, info = env.step(action)
            observations.append(observation)
            rewards.append(reward)
            actions.append(action)
            done = terminated or truncated
        rust_observations, rust_rewards = _core.rust_rollout(seed, actions, skill=skill, reward=mode)
        assert np.array_equal(np.array(observations), np.array(rust_observations, dtype=np.float32))
        assert rewards == rust_rewards
        assert info["winner"] in (1, -1)


def test_the_same_seed_is_the_same_match():
    def play(seed):
        env = tennis_rl.TennisEnv(skill=0.9)
        observation, info = env.reset(seed=seed)
        trace = [observation]
        for _ in range(300):
            action = tennis_rl.oracle_action(observation.tolist(), 0.9)
            observation, _, terminated, truncated, info = env.step(action)
            trace.append(observation)
            if terminated or truncated:
                break
        return np.array(trace)

    assert np.array_equal(play(5), play(5))
    assert not np.array_equal(play(5), play(6))


def test_the_vector_env_plays_the_single_envs_matches():
    n, seed = 4, 21
    vec = tennis_rl.TennisVecEnv(n, skill=0.8)
    observations, infos = vec.reset(seed=seed)
    singles = []
    for i in range(n):
        env = tennis_rl.TennisEnv(skill=0.8)
        env.reset(seed=seed)
        for _ in range(i):  # slot i plays match i of the sequence
            env.reset()
        singles.append(env)
    rng = np.random.default_rng(2)
    alive = [True] * n
    for _ in range(400):
        actions = np.array([random_valid(m, rng) for m in infos["action_mask"]])
        observations, rewards, terminated, truncated, infos = vec.step(actions)
        for i, env in enumerate(singles):
            if not alive[i]:
                continue
            single = env.step(int(actions[i]))
            assert rewards[i] == single[1]
            if terminated[i] or truncated[i]:
                assert np.array_equal(infos["final_obs"][i], single[0])
                alive[i] = False
            else:
                assert np.array_equal(observations[i], single[0])


def test_the_random_policys_rates_agree_with_the_rust_sweep():
    skill, matches = 0.9, 3000
    vec = tennis_rl.TennisVecEnv(250, skill=skill)
    _, infos = vec.reset(seed=101)
    rng = np.random.default_rng(3)
    wins, finished = 0, 0
    while finished < matches:
        noise = rng.random(infos["action_mask"].shape) * infos["action_mask"]
        _, _, terminated, truncated, infos = vec.step(noise.argmax(axis=1))
        done = terminated | truncated
        wins += int((infos["done_winner"][done] == 1).sum())
        finished += int(done.sum())
    python_rate = wins / finished
    rust_rate, _, _, _ = _core.rust_random_rates(skill, matches, seed=202)
    standard_error = np.sqrt(python_rate * (1 - python_rate) / finished + rust_rate * (1 - rust_rate) / matches)
    assert abs(python_rate - rust_rate) < 4.5 * standard_error, (python_rate, rust_rate)
    # Both near the random policy's exact fatigue-free value (fatigue costs it about a point).
    exact = tennis_rl.exact_match_win(skill, policy="random")
    assert abs(python_rate - exact) < 0.01 + 4.5 * np.sqrt(exact * (1 - exact) / finished)


def test_the_exact_tools():
    env = tennis_rl.TennisEnv(skill=0.9)
    observation, _ = env.reset(seed=1)
    assert tennis_rl.ACTION_NAMES[tennis_rl.oracle_action(observation.tolist(), 0.9)] == "serve_flat_wide"
    regrets = np.array(tennis_rl.action_regrets(observation.tolist(), 0.9))
    assert regrets[0] == 0.0 and np.all(regrets[1:3] > 0) and np.all(np.isnan(regrets[3:]))
    assert env.oracle_action(observation) == 0
    assert np.array_equal(env.action_regrets(observation), regrets, equal_nan=True)
    assert tennis_rl.exact_match_win(0.9) == pytest.approx(0.6414, abs=5e-4)
    assert tennis_rl.exact_match_win(0.9, policy="random") < tennis_rl.exact_match_win(0.9)
    serve, ret = tennis_rl.exact_point_win(0.9)
    assert serve[0] == pytest.approx(0.5715, abs=5e-4) and ret[0] == pytest.approx(0.4689, abs=5e-4)


def test_bad_input_is_a_clear_error():
    env = tennis_rl.TennisEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError, match="not valid in the serve phase"):
        env.step(5)
    with pytest.raises(ValueError, match="not an action id"):
        env.step(12)
    for kwargs in [{"skill": 1.5}, {"reward": "score"}, {"best_of": 5}]:
        with pytest.raises(ValueError):
            tennis_rl.TennisEnv(**kwargs)
    with pytest.raises(ValueError, match="skill"):
        tennis_rl.oracle_action([0.0] * 18, 2.0)
    with pytest.raises(ValueError, match="18 floats"):
        tennis_rl.action_regrets([0.0] * 5, 0.5)
    vec = tennis_rl.TennisVecEnv(2)
    vec.reset(seed=0)
    with pytest.raises(ValueError, match="2 matches"):
        vec.step(np.array([0]))
    with pytest.raises(ValueError, match="match 1"):
        vec.step(np.array([0, 7]))


def test_the_neutral_rule_plays_the_phases_neutral_shot_and_says_so():
    # Uniform over all ten ids, as an algorithm without masks plays: under "neutral" every
    # invalid id becomes its phase's neutral shot, flagged, and the match is the one a strict
    # environment plays with those shots.
    neutral = {"serve": 2, "return": 4, "rally": 7}
    rng = np.random.default_rng(5)
    permissive = tennis_rl.TennisEnv(skill=0.9, invalid_action="neutral")
    strict = tennis_rl.TennisEnv(skill=0.9)
    observation, info = permissive.reset(seed=21)
    strict_observation, strict_info = strict.reset(seed=21)
    flagged = steps = 0
    done = False
    while not done:
        action = int(rng.integers(10))
        valid = bool(info["action_mask"][action])
        played = action if valid else neutral[info["phase"]]
        observation, reward, terminated, truncated, info = permissive.step(action)
        strict_observation, strict_reward, *_ , strict_info = strict.step(played)
        assert info["invalid_action"] == (not valid)
        assert np.array_equal(observation, strict_observation) and reward == strict_reward
        flagged += not valid
        steps += 1
        done = terminated or truncated
    assert steps > 100 and 0.4 * steps < flagged < 0.9 * steps, (flagged, steps)
    assert strict_info["invalid_action"] is False
    vec = tennis_rl.TennisVecEnv(2, invalid_action="neutral")
    vec.reset(seed=0)
    *_, infos = vec.step(np.array([0, 7]))  # both serve: 7 is a rally shot
    assert infos["invalid_action"].tolist() == [False, True]
    with pytest.raises(ValueError, match="invalid_action"):
        tennis_rl.TennisEnv(invalid_action="skip")
    with pytest.raises(ValueError, match="not an action id"):
        permissive.reset(seed=0)
        permissive.step(12)


def test_the_vector_env_is_a_gymnasium_vector_env():
    vec = tennis_rl.TennisVecEnv(8, skill=0.9, reward="points")
    assert isinstance(vec, gym.vector.VectorEnv)
    assert vec.metadata["autoreset_mode"] == gym.vector.AutoresetMode.SAME_STEP
    assert vec.observation_space.shape == (8, 18) and vec.action_space.shape == (8,)
    # Gymnasium's episode statistics around it: the returns it reports are the sums of the
    # rewards of the matches played, match by match.
    wrapped = gym.wrappers.vector.RecordEpisodeStatistics(vec)
    observations, infos = wrapped.reset(seed=3)
    assert wrapped.observation_space.contains(observations)
    rng = np.random.default_rng(2)
    running = np.zeros(8)
    expected, reported = [], []
    while len(reported) < 20:
        noise = rng.random((8, 10)) * infos["action_mask"]
        observations, rewards, terminated, truncated, infos = wrapped.step(noise.argmax(axis=1))
        running += rewards
        ended = terminated | truncated
        assert np.array_equal(infos["_final_obs"], ended)
        if ended.any():
            assert np.array_equal(infos["_episode"], ended)
            expected += running[ended].tolist()
            reported += infos["episode"]["r"][ended].tolist()
            running[ended] = 0
    assert reported == pytest.approx(expected)


def play(vec, steps, seed):
    """Random valid actions for `steps` steps; every array returned, copied."""
    observations, infos = vec.reset(seed=seed)
    rng = np.random.default_rng(seed)
    trace = [observations.copy()]
    for _ in range(steps):
        actions = (rng.random((vec.num_envs, 10)) * infos["action_mask"]).argmax(axis=1)
        observations, rewards, terminated, truncated, infos = vec.step(actions)
        trace += [observations.copy(), rewards.copy(), terminated.copy(), truncated.copy(),
                  infos["final_obs"].copy(), infos["_final_obs"].copy()]
    return trace


def test_the_vector_envs_buffers_copies_and_threads():
    steps = 1500
    copied = tennis_rl.TennisVecEnv(16, skill=0.6, best_of=1)
    shared = tennis_rl.TennisVecEnv(16, skill=0.6, best_of=1, copy=False)
    reference = play(copied, steps, seed=8)
    assert all(np.array_equal(a, b) for a, b in zip(reference, play(shared, steps, seed=8)))
    # copy=False hands back the env's own arrays, overwritten by the next step; copy=True fresh
    # arrays that stay as they were.
    kept, _ = copied.reset(seed=1)
    before = kept.copy()
    copied.step(np.zeros(16, dtype=np.int64))
    assert np.array_equal(kept, before)
    first, _ = shared.reset(seed=1)
    second, *_ = shared.step(np.zeros(16, dtype=np.int64))
    assert first is second
    # A finished match's last observation where it finished, zeros elsewhere.
    finals, ended = reference[5::6], reference[6::6]
    assert sum(e.sum() for e in ended) > 16
    for final, done in zip(finals, ended):
        assert not final[~done].any()
    # Two threads stepping two envs at once (the GIL released while Rust plays) play what each
    # plays alone.
    results = {}

    def run(key):
        results[key] = play(tennis_rl.TennisVecEnv(16, skill=0.6, best_of=1), steps, seed=8)

    threads = [threading.Thread(target=run, args=(k,)) for k in range(2)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    for key in range(2):
        assert all(np.array_equal(a, b) for a, b in zip(reference, results[key]))


def test_a_playing_opponent_and_its_exact_best_response():
    # The opponent's position reaches the net against a net-rusher, never against the paper's.
    for opponent, comes_in in [("net-rusher", True), ("paper", False)]:
        env = tennis_rl.TennisEnv(skill=0.6, opponent=opponent)
        observation, info = env.reset(seed=4)
        rng = np.random.default_rng(4)
        at_net = 0
        for _ in range(3000):
            observation, _, terminated, truncated, info = env.step(random_valid(info["action_mask"], rng))
            at_net += observation[tennis_rl.FEATURES["opponent_position"]] == 2.0
            if terminated or truncated:
                observation, info = env.reset()
        assert (at_net > 300) == comes_in, (opponent, at_net)
    # The exact best response to a style beats random play against it and the equilibrium; the
    # paper's opponent keeps its figures.
    best = tennis_rl.exact_match_win(0.5, opponent="baseliner")
    random_play = tennis_rl.exact_match_win(0.5, policy="random", opponent="baseliner")
    equilibrium = tennis_rl.exact_match_win(0.5, policy="equilibrium", opponent="baseliner")
    assert best == pytest.approx(0.6616, abs=1e-4) and best > random_play and best > equilibrium
    assert equilibrium == pytest.approx(0.5, abs=1e-3)
    assert tennis_rl.exact_match_win(0.9) == pytest.approx(0.6414, abs=1e-4)
    with pytest.raises(ValueError, match="net-rusher"):
        tennis_rl.TennisEnv(opponent="federer")
    with pytest.raises(ValueError, match="external"):
        tennis_rl.TennisVecEnv(2, opponent="external")
    with pytest.raises(ValueError, match="equilibrium"):
        tennis_rl.exact_match_win(0.5, policy="greedy", opponent="baseliner")


def test_a_player_of_your_own_in_the_opponents_seat():
    calls = []

    def first_valid(observation, mask):
        calls.append((list(observation), list(mask)))
        return int(np.flatnonzero(mask)[0])

    def rusher(observation, mask):
        # approach_net (8) whenever it is valid, else the phase's first action.
        return 8 if mask[8] else int(np.flatnonzero(mask)[0])

    net = tennis_rl.FEATURES["opponent_position"]
    for opponent, comes_in in [(first_valid, False), (rusher, True)]:
        env = tennis_rl.TennisEnv(skill=0.6, opponent=opponent)
        observation, info = env.reset(seed=2)
        rng = np.random.default_rng(2)
        at_net, steps, done = 0, 0, False
        while not done:
            observation, _, terminated, truncated, info = env.step(random_valid(info["action_mask"], rng))
            at_net += observation[net] == 2.0
            steps += 1
            done = terminated or truncated
        assert (at_net > 50) == comes_in, (opponent.__name__, at_net, steps)
    # It is asked in the opponent's seat: 18 features and a mask of one phase's actions.
    assert calls and all(len(o) == 18 and sum(m) in (3, 4) for o, m in calls)
    # Its errors and its invalid actions come out of step, and the match must be reset.
    def broken(observation, mask):
        raise RuntimeError("no idea")

    for chooser, error, says in [(broken, RuntimeError, "no idea"), (lambda o, m: 0 if m[8] else 8, ValueError, "the opponent chose action")]:
        env = tennis_rl.TennisEnv(opponent=chooser)
        _, info = env.reset(seed=1)
        rng = np.random.default_rng(1)
        with pytest.raises(error, match=says):
            for _ in range(50):
                _, _, terminated, _, info = env.step(random_valid(info["action_mask"], rng))
                if terminated:
                    _, info = env.reset()
        with pytest.raises(ValueError, match="call reset"):
            env.step(random_valid(info["action_mask"], rng))
        env.reset(seed=1)
    with pytest.raises(TypeError, match="a Policy or a callable"):
        tennis_rl.TennisEnv(opponent=3)
