//! `tennis_rl._core`: the simulator (tennis-sim only: no tch, no zenoh) for Python. One match
//! (`Core`, under `tennis_rl.TennisEnv`), many matches stepped together in Rust with NumPy arrays
//! in and out (`VecCore`, under `tennis_rl.TennisVecEnv`), and the exact tools: the optimum's
//! action and every action's exact regret for an observation, the exact point and match win
//! probabilities. Seeds: match `k` after `reset(seed)` plays with `derive_seed([seed, k])`.

use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use tennis_sim::rules::EVALUATION_SAFETY_CAP_STEPS;
use tennis_sim::{
    decision_of, derive_seed, play_out, Action, BestOf, DecisionState, Feature, Match,
    MatchConfig, Phase, PointModel, PointObjective, RandomPolicy, RewardMode, ScoringProbabilities, ACTION_COUNT, OBSERVATION_SIZE,
};

fn value_error(message: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(message.to_string())
}

/// The rules of every match of an environment, checked.
fn match_config(
    skill: f64,
    reward: &str,
    fatigue: bool,
    best_of: u8,
    max_steps: Option<u32>,
) -> PyResult<MatchConfig> {
    let best_of = match best_of {
        1 => BestOf::One,
        3 => BestOf::Three,
        other => return Err(value_error(format!("best_of {other}: use 1 or 3"))),
    };
    let config = MatchConfig {
        skill,
        best_of,
        reward_mode: reward.parse::<RewardMode>().map_err(value_error)?,
        fatigue,
        max_steps: max_steps.unwrap_or(EVALUATION_SAFETY_CAP_STEPS),
    };
    config.validate().map_err(value_error)?;
    Ok(config)
}

/// What an environment does with an action id of another phase than the match's.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum InvalidActionRule {
    /// Refuse it (`ValueError`): the simulator's own rule.
    Raise,
    /// Play the phase's neutral shot instead (serve kick to the body, neutral return, neutral
    /// rally ball), and say so in the step's info: for algorithms that know no masks.
    Neutral,
}

impl InvalidActionRule {
    fn parse(text: &str) -> PyResult<InvalidActionRule> {
        match text {
            "raise" => Ok(InvalidActionRule::Raise),
            "neutral" => Ok(InvalidActionRule::Neutral),
            other => Err(value_error(format!("invalid_action {other:?}: use \"raise\" or \"neutral\""))),
        }
    }
}

/// The neutral shot of a phase, what `InvalidActionRule::Neutral` plays.
fn neutral_action(phase: Phase) -> Action {
    match phase {
        Phase::Serve => Action::ServeKickBody,
        Phase::Return => Action::ReturnNeutral,
        Phase::Rally => Action::RallyNeutral,
    }
}

/// The action an id names and whether the rule replaced it: an id of no action is always an
/// error; one of another phase is an error or the phase's neutral shot, as `rule` says.
fn checked_action(state: &Match, id: i64, rule: InvalidActionRule) -> PyResult<(Action, bool)> {
    let phase = state.phase();
    let action = usize::try_from(id)
        .ok()
        .and_then(Action::from_id)
        .ok_or_else(|| value_error(format!("action {id} is not an action id (0 to 9)")))?;
    if action.phase() == phase {
        return Ok((action, false));
    }
    if rule == InvalidActionRule::Neutral {
        return Ok((neutral_action(phase), true));
    }
    let valid: Vec<String> =
        phase.actions().iter().map(|a| format!("{} {}", a.id(), a.name())).collect();
    Err(value_error(format!(
        "action {id} ({action}) is not valid in the {phase} phase; valid: {} \
         (invalid_action=\"neutral\" plays the phase's neutral shot instead)",
        valid.join(", ")
    )))
}

/// One match at a time.
#[pyclass(module = "tennis_rl._core")]
struct Core {
    config: MatchConfig,
    rule: InvalidActionRule,
    seed: u64,
    episode: u64,
    state: Match,
}

#[pymethods]
impl Core {
    #[new]
    #[pyo3(signature = (skill, reward, fatigue, best_of, max_steps, invalid_action))]
    fn new(
        skill: f64,
        reward: &str,
        fatigue: bool,
        best_of: u8,
        max_steps: Option<u32>,
        invalid_action: &str,
    ) -> PyResult<Core> {
        let config = match_config(skill, reward, fatigue, best_of, max_steps)?;
        let rule = InvalidActionRule::parse(invalid_action)?;
        let state = Match::new(config, derive_seed(&[0, 0])).map_err(value_error)?;
        Ok(Core { config, rule, seed: 0, episode: 0, state })
    }

    /// A new match: `seed` starts a new sequence of matches; without it the next match of the
    /// current sequence. Returns the 18 observation floats.
    #[pyo3(signature = (seed=None))]
    fn reset(&mut self, seed: Option<u64>) -> PyResult<Vec<f32>> {
        match seed {
            Some(seed) => {
                self.seed = seed;
                self.episode = 0;
            }
            None => self.episode += 1,
        }
        self.state = Match::new(self.config, derive_seed(&[self.seed, self.episode]))
            .map_err(value_error)?;
        Ok(self.state.observation().to_vec())
    }

    /// Plays one shot: (observation, reward, terminated, truncated, point winner: 1 agent,
    /// -1 opponent, 0 none, whether the invalid-action rule replaced the action).
    #[allow(clippy::type_complexity)]
    fn step(&mut self, action: i64) -> PyResult<(Vec<f32>, f64, bool, bool, i8, bool)> {
        if self.state.is_over() {
            return Err(value_error("the match is over: call reset() first"));
        }
        let (action, replaced) = checked_action(&self.state, action, self.rule)?;
        let outcome = self.state.step(action).map_err(value_error)?;
        let winner = match outcome.point_winner {
            Some(tennis_sim::Player::Agent) => 1,
            Some(tennis_sim::Player::Opponent) => -1,
            None => 0,
        };
        Ok((
            self.state.observation().to_vec(),
            outcome.reward,
            outcome.terminated,
            outcome.truncated,
            winner,
            replaced,
        ))
    }

    fn action_mask(&self) -> [bool; ACTION_COUNT] {
        self.state.action_mask()
    }

    fn phase(&self) -> &'static str {
        self.state.phase().name()
    }

    /// Sets and games so far, agent first, and the winner (1, -1 or 0 while going on).
    fn score(&self) -> ([u8; 2], [u8; 2], i8) {
        let score = self.state.score();
        let p = tennis_sim::Player::Agent;
        let winner = match self.state.stats().winner {
            Some(tennis_sim::Player::Agent) => 1,
            Some(tennis_sim::Player::Opponent) => -1,
            None => 0,
        };
        ([score.sets(p), score.sets(p.other())], [score.games(p), score.games(p.other())], winner)
    }
}

/// Observations `[n, 18]` and action masks `[n, 10]`.
type ObservationsAndMasks<'py> = (Bound<'py, PyArray2<f32>>, Bound<'py, PyArray2<bool>>);

/// `n` matches stepped together; a match that ends is replaced by the next of its sequence at
/// once (its last observation is kept for the caller).
#[pyclass(module = "tennis_rl._core")]
struct VecCore {
    config: MatchConfig,
    rule: InvalidActionRule,
    seed: u64,
    started: u64,
    matches: Vec<Match>,
    /// Per match: its index in the sequence (for the seeds).
    indices: Vec<u64>,
}

#[pymethods]
impl VecCore {
    #[new]
    #[pyo3(signature = (n, skill, reward, fatigue, best_of, max_steps, invalid_action))]
    fn new(
        n: usize,
        skill: f64,
        reward: &str,
        fatigue: bool,
        best_of: u8,
        max_steps: Option<u32>,
        invalid_action: &str,
    ) -> PyResult<VecCore> {
        if n == 0 {
            return Err(value_error("a vector environment needs at least one match"));
        }
        let config = match_config(skill, reward, fatigue, best_of, max_steps)?;
        let rule = InvalidActionRule::parse(invalid_action)?;
        let mut core = VecCore {
            config,
            rule,
            seed: 0,
            started: 0,
            matches: Vec::new(),
            indices: Vec::new(),
        };
        core.start(0, n)?;
        Ok(core)
    }

    /// New matches from `seed`: match `i` is the sequence's match `i`, the next ones follow.
    /// Returns observations `[n, 18]` and action masks `[n, 10]`.
    fn reset<'py>(&mut self, py: Python<'py>, seed: u64) -> PyResult<ObservationsAndMasks<'py>> {
        let n = self.matches.len();
        self.start(seed, n)?;
        Ok((self.observations(py), self.masks(py)))
    }

    /// One shot in every match. Returns observations (after the replacement of finished
    /// matches), rewards, terminated, truncated, the finished matches' last observations
    /// (zeros elsewhere), their winner (1 agent, -1 opponent, 0 not finished), the masks, and
    /// where the invalid-action rule replaced the action.
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: PyReadonlyArray1<'py, i64>,
    ) -> PyResult<(
        Bound<'py, PyArray2<f32>>,
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<bool>>,
        Bound<'py, PyArray1<bool>>,
        Bound<'py, PyArray2<f32>>,
        Bound<'py, PyArray1<i8>>,
        Bound<'py, PyArray2<bool>>,
        Bound<'py, PyArray1<bool>>,
    )> {
        let actions = actions.as_slice()?;
        let n = self.matches.len();
        if actions.len() != n {
            return Err(value_error(format!("{} actions for {n} matches", actions.len())));
        }
        // Every action is checked before any match moves.
        let (chosen, replaced): (Vec<Action>, Vec<bool>) = self
            .matches
            .iter()
            .zip(actions)
            .enumerate()
            .map(|(i, (state, &id))| {
                checked_action(state, id, self.rule)
                    .map_err(|e| value_error(format!("match {i}: {e}")))
            })
            .collect::<PyResult<Vec<_>>>()?
            .into_iter()
            .unzip();
        let mut rewards = vec![0.0; n];
        let mut terminated = vec![false; n];
        let mut truncated = vec![false; n];
        let mut final_observations = vec![0.0f32; n * OBSERVATION_SIZE];
        let mut winners = vec![0i8; n];
        for i in 0..n {
            let outcome = self.matches[i].step(chosen[i]).map_err(value_error)?;
            rewards[i] = outcome.reward;
            terminated[i] = outcome.terminated;
            truncated[i] = outcome.truncated;
            if outcome.done() {
                final_observations[i * OBSERVATION_SIZE..(i + 1) * OBSERVATION_SIZE]
                    .copy_from_slice(&self.matches[i].observation());
                winners[i] = match self.matches[i].stats().winner {
                    Some(tennis_sim::Player::Agent) => 1,
                    Some(tennis_sim::Player::Opponent) => -1,
                    None => 0,
                };
                self.replace(i)?;
            }
        }
        let final_observations =
            PyArray1::from_vec(py, final_observations).reshape([n, OBSERVATION_SIZE])?;
        Ok((
            self.observations(py),
            PyArray1::from_vec(py, rewards),
            PyArray1::from_vec(py, terminated),
            PyArray1::from_vec(py, truncated),
            final_observations,
            PyArray1::from_vec(py, winners),
            self.masks(py),
            PyArray1::from_vec(py, replaced),
        ))
    }

    fn __len__(&self) -> usize {
        self.matches.len()
    }
}

impl VecCore {
    fn start(&mut self, seed: u64, n: usize) -> PyResult<()> {
        self.seed = seed;
        self.indices = (0..n as u64).collect();
        self.started = n as u64;
        self.matches = self
            .indices
            .iter()
            .map(|&k| Match::new(self.config, derive_seed(&[seed, k])))
            .collect::<Result<_, _>>()
            .map_err(value_error)?;
        Ok(())
    }

    fn replace(&mut self, i: usize) -> PyResult<()> {
        let k = self.started;
        self.started += 1;
        self.indices[i] = k;
        self.matches[i] =
            Match::new(self.config, derive_seed(&[self.seed, k])).map_err(value_error)?;
        Ok(())
    }

    fn observations<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f32>> {
        let flat: Vec<f32> = self.matches.iter().flat_map(|m| m.observation()).collect();
        PyArray1::from_vec(py, flat)
            .reshape([self.matches.len(), OBSERVATION_SIZE])
            .expect("n x 18 floats")
    }

    fn masks<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<bool>> {
        let flat: Vec<bool> = self.matches.iter().flat_map(|m| m.action_mask()).collect();
        PyArray1::from_vec(py, flat).reshape([self.matches.len(), ACTION_COUNT]).expect("n x 10")
    }
}

/// The decision an observation poses to the point model: its phase and state.
fn decision(observation: &[f32]) -> PyResult<(Phase, DecisionState)> {
    decision_of(observation).map_err(value_error)
}

fn model(skill: f64) -> PyResult<PointModel> {
    if !(0.0..=1.0).contains(&skill) {
        return Err(value_error(format!("opponent skill {skill} is outside [0, 1]")));
    }
    Ok(PointModel::solve(skill, PointObjective::WinMaximising))
}

/// The exact optimum's action for an observation against an opponent of `skill`.
#[pyfunction]
fn oracle_action(observation: Vec<f32>, skill: f64) -> PyResult<usize> {
    let (phase, state) = decision(&observation)?;
    let model = model(skill)?;
    Ok(model.best_action(phase, state.pressure, state.rally_length, state.agent_at_net).id())
}

/// Each action's exact regret (point-win probability given up against the optimum's action;
/// fatigue-free point model) for an observation; NaN for actions not valid in its phase.
#[pyfunction]
fn action_regrets(observation: Vec<f32>, skill: f64) -> PyResult<Vec<f64>> {
    let (phase, state) = decision(&observation)?;
    let model = model(skill)?;
    Ok(Action::ALL
        .iter()
        .map(|&a| if a.phase() == phase { model.regret(state, a) } else { f64::NAN })
        .collect())
}

fn objective(policy: &str) -> PyResult<PointObjective> {
    match policy {
        "oracle" => Ok(PointObjective::WinMaximising),
        "random" => Ok(PointObjective::UniformRandom),
        other => Err(value_error(format!("policy {other:?}: use oracle or random"))),
    }
}

/// The exact point-win probabilities of the optimum (or the random policy): serve and return,
/// each on normal and on pressure points.
#[pyfunction]
#[pyo3(signature = (skill, policy="oracle"))]
fn exact_point_win(skill: f64, policy: &str) -> PyResult<([f64; 2], [f64; 2])> {
    model(skill)?;
    let points = PointModel::solve(skill, objective(policy)?).point_win_probabilities();
    Ok((points.serve, points.ret))
}

/// The exact match-win probability of the optimum (or the random policy), fatigue off.
#[pyfunction]
#[pyo3(signature = (skill, best_of=3, policy="oracle"))]
fn exact_match_win(skill: f64, best_of: u8, policy: &str) -> PyResult<f64> {
    let config = match_config(skill, "paper", false, best_of, None)?;
    let points = PointModel::solve(skill, objective(policy)?).point_win_probabilities();
    Ok(ScoringProbabilities::compute(&points, config.best_of).match_win)
}

/// Plays `actions` in the match a `TennisEnv` plays after `reset(seed)`, in Rust alone: the
/// observations after each shot and the rewards (for the trajectory test).
#[pyfunction]
#[pyo3(signature = (seed, actions, skill=0.5, reward="paper", fatigue=true, best_of=3))]
fn rust_rollout(
    seed: u64,
    actions: Vec<i64>,
    skill: f64,
    reward: &str,
    fatigue: bool,
    best_of: u8,
) -> PyResult<(Vec<Vec<f32>>, Vec<f64>)> {
    let config = match_config(skill, reward, fatigue, best_of, None)?;
    let mut state = Match::new(config, derive_seed(&[seed, 0])).map_err(value_error)?;
    let mut observations = vec![state.observation().to_vec()];
    let mut rewards = Vec::new();
    for id in actions {
        let (action, _) = checked_action(&state, id, InvalidActionRule::Raise)?;
        let outcome = state.step(action).map_err(value_error)?;
        observations.push(state.observation().to_vec());
        rewards.push(outcome.reward);
    }
    Ok((observations, rewards))
}

/// The random policy's match-win rate and serve and return points won over `matches` matches
/// played in Rust with the sweep's own random policy (for the agreement test).
#[pyfunction]
#[pyo3(signature = (skill, matches, seed=0))]
fn rust_random_rates(skill: f64, matches: u64, seed: u64) -> PyResult<(f64, f64, f64)> {
    let config = match_config(skill, "paper", true, 3, None)?;
    let (mut wins, mut serve, mut ret) =
        (0u64, tennis_sim::PointTally::default(), tennis_sim::PointTally::default());
    for k in 0..matches {
        let mut state = Match::new(config, derive_seed(&[seed, k])).map_err(value_error)?;
        play_out(&mut state, &mut RandomPolicy::new(derive_seed(&[seed, k, 1])))
            .map_err(value_error)?;
        let stats = state.stats();
        wins += u64::from(stats.agent_won());
        serve.add(&stats.serve_points.total());
        ret.add(&stats.return_points.total());
    }
    Ok((wins as f64 / matches.max(1) as f64, serve.rate(), ret.rate()))
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Core>()?;
    m.add_class::<VecCore>()?;
    m.add_function(wrap_pyfunction!(oracle_action, m)?)?;
    m.add_function(wrap_pyfunction!(action_regrets, m)?)?;
    m.add_function(wrap_pyfunction!(exact_point_win, m)?)?;
    m.add_function(wrap_pyfunction!(exact_match_win, m)?)?;
    m.add_function(wrap_pyfunction!(rust_rollout, m)?)?;
    m.add_function(wrap_pyfunction!(rust_random_rates, m)?)?;
    m.add("OBSERVATION_SIZE", OBSERVATION_SIZE)?;
    // The observation's features by name, in place order, and the largest value the rules give
    // each (None: unbounded).
    m.add("FEATURE_NAMES", Feature::ALL.map(Feature::name).to_vec())?;
    m.add("FEATURE_BOUNDS", Feature::ALL.map(Feature::bound).to_vec())?;
    m.add("ACTION_COUNT", ACTION_COUNT)?;
    m.add("ACTION_NAMES", Action::ALL.map(Action::name).to_vec())?;
    Ok(())
}
