//! `tennis_rl._core`: the simulator and its exact tools (tennis-sim and tennis-solve: no tch, no
//! zenoh) for Python. One match
//! (`Core`, under `tennis_rl.TennisEnv`), many matches stepped together in Rust with NumPy arrays
//! in and out (`VecCore`, under `tennis_rl.TennisVecEnv`), and the exact tools: the optimum's
//! action and every action's exact regret for an observation, the exact point and match win
//! probabilities; the predictor (`tennis_solve::predictor`) for a situation given as JSON, with the
//! values of a network Python evaluated or a baseline's. Seeds: match `k` after `reset(seed)`
//! plays with `derive_seed([seed, k])`.

use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use tennis_sim::rules::EVALUATION_SAFETY_CAP_STEPS;
use tennis_sim::{
    decision_of, derive_seed, play_out, Action, BestOf, DecisionState, Feature, Match, MatchConfig,
    Phase, RandomPolicy, RewardMode, ACTION_COUNT, OBSERVATION_SIZE,
};
use tennis_solve::predictor::{situation_state, Advice, OracleAdvice, SituationSpec, ValuesAdvice};
use tennis_solve::{
    PlayingTable, PointGame, PointModel, PointObjective, ScoringProbabilities, Side,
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
    opponent: &str,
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
        opponent: opponent.parse::<tennis_sim::Opponent>().map_err(value_error)?,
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
            other => {
                Err(value_error(format!("invalid_action {other:?}: use \"raise\" or \"neutral\"")))
            }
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

/// The action an id names in a match's `phase` and whether the rule replaced it: an id of no
/// action is always an error; one of another phase is an error or the phase's neutral shot, as
/// `rule` says.
fn checked_action(
    phase: Phase,
    id: i64,
    rule: InvalidActionRule,
) -> Result<(Action, bool), String> {
    let action = usize::try_from(id)
        .ok()
        .and_then(Action::from_id)
        .ok_or_else(|| format!("action {id} is not an action id (0 to 9)"))?;
    if action.phase() == phase {
        return Ok((action, false));
    }
    if rule == InvalidActionRule::Neutral {
        return Ok((neutral_action(phase), true));
    }
    let valid: Vec<String> =
        phase.actions().iter().map(|a| format!("{} {}", a.id(), a.name())).collect();
    Err(format!(
        "action {id} ({action}) is not valid in the {phase} phase; valid: {} \
         (invalid_action=\"neutral\" plays the phase's neutral shot instead)",
        valid.join(", ")
    ))
}

/// One match at a time; the opponent's shots by the rules, or by a Python callable.
#[pyclass(module = "tennis_rl._core")]
struct Core {
    config: MatchConfig,
    rule: InvalidActionRule,
    seed: u64,
    episode: u64,
    state: Match,
    /// Chooses a playing opponent's shots: `(observation from its seat, its action mask) ->
    /// action id`.
    chooser: Option<Py<PyAny>>,
    /// The chooser failed during a step: the match stands mid-shot until the next reset.
    broken: bool,
}

/// A Python callable in the opponent's seat. The first error it raises, or the first action
/// it gives that its phase does not allow, is kept (its phase's neutral shot is played instead)
/// and raised once the step is over.
struct CallableOpponent<'a, 'py> {
    py: Python<'py>,
    chooser: &'a Py<PyAny>,
    error: Option<PyErr>,
}

impl CallableOpponent<'_, '_> {
    fn ask(&self, state: &Match) -> PyResult<Action> {
        let phase = state.opponent_phase();
        let observation = state.opponent_observation().to_vec();
        let mask = phase.mask().to_vec();
        let id: i64 = self.chooser.call1(self.py, (observation, mask))?.extract(self.py)?;
        let action = usize::try_from(id).ok().and_then(Action::from_id);
        match action.filter(|a| a.phase() == phase) {
            Some(action) => Ok(action),
            None => Err(value_error(format!(
                "the opponent chose action {id}, not one of its {phase} phase's: {:?}",
                phase.actions().iter().map(|a| a.id()).collect::<Vec<_>>()
            ))),
        }
    }
}

impl tennis_sim::OpponentPolicy for CallableOpponent<'_, '_> {
    fn choose(&mut self, state: &Match) -> Action {
        match self.ask(state) {
            Ok(action) => action,
            Err(error) => {
                self.error.get_or_insert(error);
                neutral_action(state.opponent_phase())
            }
        }
    }
}

#[pymethods]
impl Core {
    #[new]
    #[pyo3(signature = (skill, reward, fatigue, best_of, max_steps, invalid_action, opponent, chooser=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        skill: f64,
        reward: &str,
        fatigue: bool,
        best_of: u8,
        max_steps: Option<u32>,
        invalid_action: &str,
        opponent: &str,
        chooser: Option<Py<PyAny>>,
    ) -> PyResult<Core> {
        let mut config = match_config(skill, reward, fatigue, best_of, max_steps, opponent)?;
        if chooser.is_some() {
            config.opponent = tennis_sim::Opponent::External;
        }
        let rule = InvalidActionRule::parse(invalid_action)?;
        let state = Match::new(config, derive_seed(&[0, 0])).map_err(value_error)?;
        Ok(Core { config, rule, seed: 0, episode: 0, state, chooser, broken: false })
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
        self.broken = false;
        self.state = Match::new(self.config, derive_seed(&[self.seed, self.episode]))
            .map_err(value_error)?;
        Ok(self.state.observation().to_vec())
    }

    /// Plays one shot: (observation, reward, terminated, truncated, point winner: 1 agent,
    /// -1 opponent, 0 none, whether the invalid-action rule replaced the action).
    #[allow(clippy::type_complexity)]
    fn step(
        &mut self,
        py: Python<'_>,
        action: i64,
    ) -> PyResult<(Vec<f32>, f64, bool, bool, i8, bool)> {
        if self.state.is_over() {
            return Err(value_error("the match is over: call reset() first"));
        }
        if self.broken {
            return Err(value_error(
                "the opponent failed during the last step: call reset() first",
            ));
        }
        let (action, replaced) =
            checked_action(self.state.phase(), action, self.rule).map_err(value_error)?;
        let outcome = match &self.chooser {
            None => self.state.step(action).map_err(value_error)?,
            Some(chooser) => {
                let mut opponent = CallableOpponent { py, chooser, error: None };
                let outcome = self.state.step_against(action, &mut opponent);
                if let Some(error) = opponent.error {
                    self.broken = true;
                    return Err(error);
                }
                outcome.map_err(value_error)?
            }
        };
        let winner = player_code(outcome.point_winner);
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
        let winner = player_code(self.state.stats().winner);
        ([score.sets(p), score.sets(p.other())], [score.games(p), score.games(p.other())], winner)
    }
}

/// The arrays a vector step writes, allocated once by the Python side and reused every step:
/// observations `[n, 18]`, rewards, terminated, truncated, the finished matches' last
/// observations `[n, 18]` (zeros elsewhere), their winner (1 agent, -1 opponent, 0 not finished),
/// the masks `[n, 10]`, and where the invalid-action rule replaced the action.
struct StepBuffers<'a> {
    observations: &'a mut [f32],
    rewards: &'a mut [f64],
    terminated: &'a mut [bool],
    truncated: &'a mut [bool],
    final_observations: &'a mut [f32],
    winners: &'a mut [i8],
    masks: &'a mut [bool],
    replaced: &'a mut [bool],
}

/// A buffer as a mutable slice of `len` elements, or a one-line error naming it.
fn buffer<'a, T: numpy::Element, D: numpy::ndarray::Dimension>(
    array: &'a mut numpy::PyReadwriteArray<'_, T, D>,
    name: &str,
    len: usize,
) -> PyResult<&'a mut [T]> {
    let slice = array
        .as_slice_mut()
        .map_err(|_| value_error(format!("the {name} buffer is not a contiguous array")))?;
    if slice.len() != len {
        return Err(value_error(format!(
            "the {name} buffer holds {} values where {len} are needed",
            slice.len()
        )));
    }
    Ok(slice)
}

/// A point's or a match's winner as Python sees it: 1 the agent, -1 the opponent, 0 none yet.
fn player_code(player: Option<tennis_sim::Player>) -> i8 {
    match player {
        Some(tennis_sim::Player::Agent) => 1,
        Some(tennis_sim::Player::Opponent) => -1,
        None => 0,
    }
}

/// `n` matches stepped together; a match that ends is replaced by the next of its sequence at
/// once (its last observation is kept for the caller). Steps write into the caller's arrays with
/// the GIL released while Rust plays.
#[pyclass(module = "tennis_rl._core")]
struct VecCore {
    config: MatchConfig,
    rule: InvalidActionRule,
    seed: u64,
    started: u64,
    matches: Vec<Match>,
    /// Each match's phase now (what its next action is checked against).
    phases: Vec<Phase>,
    /// The actions of the step being played, checked (reused from step to step).
    chosen: Vec<Action>,
    /// The matches that ended on the last step: the rows of the final observations to clear.
    ended: Vec<usize>,
}

#[pymethods]
impl VecCore {
    #[new]
    #[pyo3(signature = (n, skill, reward, fatigue, best_of, max_steps, invalid_action, opponent))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        n: usize,
        skill: f64,
        reward: &str,
        fatigue: bool,
        best_of: u8,
        max_steps: Option<u32>,
        invalid_action: &str,
        opponent: &str,
    ) -> PyResult<VecCore> {
        if n == 0 {
            return Err(value_error("a vector environment needs at least one match"));
        }
        let config = match_config(skill, reward, fatigue, best_of, max_steps, opponent)?;
        let rule = InvalidActionRule::parse(invalid_action)?;
        let mut core = VecCore {
            config,
            rule,
            seed: 0,
            started: 0,
            matches: Vec::new(),
            phases: Vec::new(),
            chosen: Vec::with_capacity(n),
            ended: Vec::new(),
        };
        core.start(0, n)?;
        Ok(core)
    }

    /// New matches from `seed` (match `i` is the sequence's match `i`, the next ones follow),
    /// their observations `[n, 18]` and action masks `[n, 10]` written into the arrays given, and
    /// the final observations' array `[n, 18]` cleared.
    fn reset_into(
        &mut self,
        seed: u64,
        mut observations: numpy::PyReadwriteArray2<'_, f32>,
        mut masks: numpy::PyReadwriteArray2<'_, bool>,
        mut final_observations: numpy::PyReadwriteArray2<'_, f32>,
    ) -> PyResult<()> {
        let n = self.matches.len();
        let observations = buffer(&mut observations, "observations", n * OBSERVATION_SIZE)?;
        let masks = buffer(&mut masks, "masks", n * ACTION_COUNT)?;
        buffer(&mut final_observations, "final observations", n * OBSERVATION_SIZE)?.fill(0.0);
        self.start(seed, n)?;
        for (i, state) in self.matches.iter().enumerate() {
            write_observation(observations, i, state);
            masks[i * ACTION_COUNT..(i + 1) * ACTION_COUNT].copy_from_slice(&state.action_mask());
        }
        Ok(())
    }

    /// One shot in every match, written into the arrays given (see `StepBuffers`), with the GIL
    /// released while the matches play. Every action is checked before any match moves.
    #[allow(clippy::too_many_arguments)]
    fn step_into(
        &mut self,
        py: Python<'_>,
        actions: PyReadonlyArray1<'_, i64>,
        mut observations: numpy::PyReadwriteArray2<'_, f32>,
        mut rewards: numpy::PyReadwriteArray1<'_, f64>,
        mut terminated: numpy::PyReadwriteArray1<'_, bool>,
        mut truncated: numpy::PyReadwriteArray1<'_, bool>,
        mut final_observations: numpy::PyReadwriteArray2<'_, f32>,
        mut winners: numpy::PyReadwriteArray1<'_, i8>,
        mut masks: numpy::PyReadwriteArray2<'_, bool>,
        mut replaced: numpy::PyReadwriteArray1<'_, bool>,
    ) -> PyResult<()> {
        let actions = actions.as_slice()?;
        let n = self.matches.len();
        if actions.len() != n {
            return Err(value_error(format!("{} actions for {n} matches", actions.len())));
        }
        let buffers = StepBuffers {
            observations: buffer(&mut observations, "observations", n * OBSERVATION_SIZE)?,
            rewards: buffer(&mut rewards, "rewards", n)?,
            terminated: buffer(&mut terminated, "terminated", n)?,
            truncated: buffer(&mut truncated, "truncated", n)?,
            final_observations: buffer(
                &mut final_observations,
                "final observations",
                n * OBSERVATION_SIZE,
            )?,
            winners: buffer(&mut winners, "winners", n)?,
            masks: buffer(&mut masks, "masks", n * ACTION_COUNT)?,
            replaced: buffer(&mut replaced, "replaced", n)?,
        };
        py.detach(|| self.play(actions, buffers)).map_err(value_error)
    }

    fn __len__(&self) -> usize {
        self.matches.len()
    }
}

/// Match `i`'s observation into row `i` of `[n, 18]`.
fn write_observation(rows: &mut [f32], i: usize, state: &Match) {
    rows[i * OBSERVATION_SIZE..(i + 1) * OBSERVATION_SIZE].copy_from_slice(&state.observation());
}

impl VecCore {
    fn start(&mut self, seed: u64, n: usize) -> PyResult<()> {
        self.seed = seed;
        self.started = n as u64;
        self.ended.clear();
        self.matches = (0..n as u64)
            .map(|k| Match::new(self.config, derive_seed(&[seed, k])))
            .collect::<Result<Vec<Match>, _>>()
            .map_err(value_error)?;
        self.phases = self.matches.iter().map(Match::phase).collect();
        Ok(())
    }

    /// The step itself, on Rust data only (it runs without the GIL).
    fn play(&mut self, actions: &[i64], out: StepBuffers<'_>) -> Result<(), String> {
        self.chosen.clear();
        for (i, (&phase, &id)) in self.phases.iter().zip(actions).enumerate() {
            let (action, was_replaced) =
                checked_action(phase, id, self.rule).map_err(|e| format!("match {i}: {e}"))?;
            self.chosen.push(action);
            out.replaced[i] = was_replaced;
        }
        // Rows of matches that did not end are zeros: only last step's rows need clearing.
        for &i in &self.ended {
            out.final_observations[i * OBSERVATION_SIZE..(i + 1) * OBSERVATION_SIZE].fill(0.0);
        }
        self.ended.clear();
        for (i, &action) in self.chosen.iter().enumerate() {
            let outcome = self.matches[i].step(action).map_err(|e| e.to_string())?;
            out.rewards[i] = outcome.reward;
            out.terminated[i] = outcome.terminated;
            out.truncated[i] = outcome.truncated;
            out.winners[i] = 0;
            if outcome.done() {
                self.ended.push(i);
                write_observation(out.final_observations, i, &self.matches[i]);
                out.winners[i] = player_code(self.matches[i].stats().winner);
                let k = self.started;
                self.started += 1;
                self.matches[i] = Match::new(self.config, derive_seed(&[self.seed, k]))
                    .map_err(|e| e.to_string())?;
            }
            let phase = self.matches[i].phase();
            self.phases[i] = phase;
            write_observation(out.observations, i, &self.matches[i]);
            out.masks[i * ACTION_COUNT..(i + 1) * ACTION_COUNT].copy_from_slice(&phase.mask());
        }
        Ok(())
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

/// The point optimum's name ("oracle", its old one, still works).
const POINT_OPTIMUM: &str = "point-optimum";

fn objective(policy: &str) -> PyResult<PointObjective> {
    match policy {
        POINT_OPTIMUM | "oracle" => Ok(PointObjective::WinMaximising),
        "random" => Ok(PointObjective::UniformRandom),
        other => Err(value_error(format!("policy {other:?}: use point-optimum or random"))),
    }
}

/// The exact point-win probabilities of the optimum (or the random policy): serve and return,
/// each on normal and on pressure points.
#[pyfunction]
#[pyo3(signature = (skill, policy=POINT_OPTIMUM))]
fn exact_point_win(skill: f64, policy: &str) -> PyResult<([f64; 2], [f64; 2])> {
    model(skill)?;
    let points = PointModel::solve(skill, objective(policy)?).point_win_probabilities();
    Ok((points.serve, points.ret))
}

/// The exact match-win probability, fatigue off, of the optimum (or the random policy) against
/// `opponent`: the paper's, or a playing style, against which "point-optimum" is the best response to
/// it; "equilibrium" (playing mode, any opponent named) is both players optimising.
#[pyfunction]
#[pyo3(signature = (skill, best_of=3, policy=POINT_OPTIMUM, opponent="paper"))]
fn exact_match_win(skill: f64, best_of: u8, policy: &str, opponent: &str) -> PyResult<f64> {
    let config = match_config(skill, "paper", false, best_of, None, opponent)?;
    if config.opponent == tennis_sim::Opponent::Paper {
        let points = PointModel::solve(skill, objective(policy)?).point_win_probabilities();
        return Ok(ScoringProbabilities::compute(&points, config.best_of).match_win);
    }
    if policy == "equilibrium" {
        let game = PointGame::solve(skill, Side::Optimise, Side::Optimise);
        return Ok(game.match_win(config.best_of));
    }
    if config.opponent.table().is_none() {
        return Err(value_error(format!(
            "the {} opponent changes its play within a match: it has no exact value",
            config.opponent
        )));
    }
    let style = tennis_solve::point_game::style_side(config.opponent);
    let game = match policy {
        POINT_OPTIMUM | "oracle" => PointGame::solve(skill, Side::Optimise, Side::Fixed(&style)),
        "random" => PointGame::solve(
            skill,
            Side::Fixed(&tennis_solve::point_game::uniform_side),
            Side::Fixed(&style),
        ),
        other => {
            return Err(value_error(format!(
                "policy {other:?}: use point-optimum, random or equilibrium against a playing style"
            )))
        }
    };
    Ok(game.match_win(config.best_of))
}

/// Solves the game's values at `skill` (fatigue on, the paper's opponent) and keeps them in the
/// per-user cache, as `tennis-solve values` does, unless they are there; the file's path.
#[pyfunction]
#[pyo3(signature = (skill, best_of=3))]
fn solve_game_values(py: Python<'_>, skill: f64, best_of: u8) -> PyResult<String> {
    let config = match_config(skill, "paper", true, best_of, None, "paper")?;
    let path = tennis_solve::values_path(skill, config.best_of, tennis_solve::VALUES_SPACING);
    if tennis_solve::GameValues::cached(skill, config.best_of).is_err() {
        py.detach(|| {
            tennis_solve::GameValues::solved(skill, config.best_of, tennis_solve::VALUES_SPACING)
                .save(&path)
        })
        .map_err(value_error)?;
    }
    Ok(path.display().to_string())
}

/// A deterministic policy's match-win in the game as played (fatigue on, the paper's opponent),
/// read on `matches` matches by the game's values as a control variate
/// (`tennis_solve::read_matches`; the values solved once by `solve_game_values`): `choose` is
/// asked for many matches at once, an `[n, 18]` array of observations in, `n` action ids out.
/// Returns (match-win, its 95% half-width, the same matches' wins counted).
#[pyfunction]
#[pyo3(signature = (skill, choose, matches=4000, seed=9001, best_of=3))]
fn game_match_win(
    py: Python<'_>,
    skill: f64,
    choose: Bound<'_, PyAny>,
    matches: u64,
    seed: u64,
    best_of: u8,
) -> PyResult<(f64, f64, f64)> {
    if matches < 2 {
        return Err(value_error(format!("matches {matches}: read at least 2")));
    }
    let config = match_config(skill, "paper", true, best_of, None, "paper")?;
    let values = tennis_solve::GameValues::cached(skill, config.best_of).map_err(value_error)?;
    let mut failure: Option<PyErr> = None;
    let mut ask = |states: &[&tennis_sim::Match]| -> Vec<Action> {
        let mut flat = Vec::with_capacity(states.len() * 18);
        for state in states {
            flat.extend(state.observation());
        }
        let answer = PyArray1::from_vec(py, flat)
            .reshape([states.len(), 18])
            .and_then(|observations| choose.call1((observations,)))
            .and_then(|ids| ids.extract::<Vec<usize>>())
            .and_then(|ids| {
                ids.into_iter()
                    .map(|id| {
                        Action::from_id(id).ok_or_else(|| value_error(format!("action id {id}")))
                    })
                    .collect::<PyResult<Vec<Action>>>()
            });
        answer.unwrap_or_else(|error| {
            failure.get_or_insert(error);
            Vec::new()
        })
    };
    let seeds = (0..matches).map(|i| tennis_solve::match_seed(seed, skill, i));
    let readings = tennis_solve::read_matches(&values, config, seeds, 0, &mut ask);
    if let Some(error) = failure {
        return Err(error);
    }
    let read = tennis_solve::GameValue::of(&readings.map_err(value_error)?);
    Ok((read.value.mean, read.value.half_width, read.sampled.mean))
}

/// Every observation of the playing mode's exact standing, `[n, 18]`: each of the agent's nodes of
/// the point game at every score of a match of `best_of` sets (its server's and its pressure's),
/// both fatigues at `fatigue` (`PlayingTable::observations`); `playing_match_win` reads a policy's
/// answers in this order.
#[pyfunction]
#[pyo3(signature = (fatigue, best_of=3))]
fn playing_observations(
    py: Python<'_>,
    fatigue: f32,
    best_of: u8,
) -> PyResult<Bound<'_, PyArray2<f32>>> {
    let config = match_config(0.5, "paper", false, best_of, None, "paper")?;
    let observations = PlayingTable::observations(config.best_of, fatigue);
    let rows = observations.len();
    PyArray1::from_vec(py, observations.into_iter().flatten().collect())
        .reshape([rows, OBSERVATION_SIZE])
}

/// A deterministic agent policy given by its answers (action ids) to `playing_observations()`,
/// in the playing mode at `skill`, fatigue off: its exact match-win against `against` (its own
/// exact best response, "best-response", or a style by name), and the equilibrium's match-win;
/// against its best response the difference is its exploitability.
#[pyfunction]
#[pyo3(signature = (skill, actions, against="best-response", best_of=3))]
fn playing_match_win(
    skill: f64,
    actions: Vec<i64>,
    against: &str,
    best_of: u8,
) -> PyResult<(f64, f64)> {
    let opponent = if against == "best-response" { "paper" } else { against };
    let config = match_config(skill, "paper", false, best_of, None, opponent)?;
    let actions = actions
        .iter()
        .map(|&id| {
            usize::try_from(id)
                .ok()
                .and_then(Action::from_id)
                .ok_or_else(|| value_error(format!("action {id} is not an action id (0 to 9)")))
        })
        .collect::<PyResult<Vec<Action>>>()?;
    let table = PlayingTable::from_choices(config.best_of, &actions)
        .map_err(|e| value_error(e.to_string()))?;
    let value = match against {
        "best-response" => table.match_win(skill, Side::Optimise),
        _ if config.opponent.table().is_some() => {
            let style = tennis_solve::point_game::style_side(config.opponent);
            table.match_win(skill, Side::Fixed(&style))
        }
        _ => {
            return Err(value_error(format!(
                "against {opponent:?}: give best-response or a style with a fixed table"
            )))
        }
    };
    Ok((value, tennis_solve::point_game::equilibrium_match_win(skill, config.best_of)))
}

/// Observations `[n, 18]` as rows; another width is an error.
fn observation_rows<'a>(
    observations: &'a PyReadonlyArray2<'_, f32>,
) -> PyResult<numpy::ndarray::ArrayView2<'a, f32>> {
    let rows = observations.as_array();
    if rows.ncols() != OBSERVATION_SIZE {
        return Err(value_error(format!(
            "observations of {} features: give [n, {OBSERVATION_SIZE}]",
            rows.ncols()
        )));
    }
    Ok(rows)
}

/// The valid-action masks `[n, 10]` of observations `[n, 18]` (each must pose a decision).
#[pyfunction]
fn observation_masks<'py>(
    py: Python<'py>,
    observations: PyReadonlyArray2<'py, f32>,
) -> PyResult<Bound<'py, PyArray2<bool>>> {
    let rows = observation_rows(&observations)?;
    let mut masks = Vec::with_capacity(rows.nrows() * ACTION_COUNT);
    for (i, row) in rows.rows().into_iter().enumerate() {
        let row: Vec<f32> = row.to_vec();
        let (phase, _) =
            decision_of(&row).map_err(|e| value_error(format!("observation {i}: {e}")))?;
        masks.extend(phase.mask());
    }
    PyArray1::from_vec(py, masks).reshape([rows.nrows(), ACTION_COUNT])
}

/// Observations `[n, 18]` as a point network is shown them, by its architecture's name:
/// `point_dueling` the point state (`tennis_sim::point_state`), `point_phase_dueling` that with
/// the flag for a rally shot (`tennis_sim::point_phase_state`), `point_fatigue_dueling` that with
/// the shapes of both fatigues (`tennis_sim::point_fatigue_state`).
#[pyfunction]
fn point_states<'py>(
    py: Python<'py>,
    observations: PyReadonlyArray2<'py, f32>,
    architecture: &str,
) -> PyResult<Bound<'py, PyArray2<f32>>> {
    let reduce = match architecture {
        "point_dueling" => tennis_sim::point_state,
        "point_phase_dueling" => tennis_sim::point_phase_state,
        "point_fatigue_dueling" => tennis_sim::point_fatigue_state,
        other => return Err(value_error(format!("{other:?} is not a point network"))),
    };
    let rows = observation_rows(&observations)?;
    let mut states: Vec<f32> = rows.iter().copied().collect();
    states.chunks_exact_mut(OBSERVATION_SIZE).for_each(reduce);
    PyArray1::from_vec(py, states).reshape([rows.nrows(), OBSERVATION_SIZE])
}

/// A situation as JSON with the predictor's names (`{"score": "40-30", "rally": 2, ...}`),
/// checked, and the opponent's skill.
fn situation_of(json: &str) -> PyResult<(tennis_sim::Situation, f64)> {
    let spec: SituationSpec =
        serde_json::from_str(json).map_err(|e| value_error(format!("situation: {e}")))?;
    spec.situation().map_err(value_error)
}

/// The observation a policy sees in a situation (JSON, the predictor's names) against
/// `opponent` (paper, or a playing style).
#[pyfunction]
#[pyo3(signature = (situation, opponent="paper"))]
fn situation_observation(situation: &str, opponent: &str) -> PyResult<Vec<f32>> {
    let (situation, skill) = situation_of(situation)?;
    let opponent = opponent.parse::<tennis_sim::Opponent>().map_err(value_error)?;
    let state = situation_state(&situation, skill, opponent).map_err(value_error)?;
    Ok(state.observation().to_vec())
}

/// The predictor's answer for a situation (JSON, the predictor's names) as JSON, the same as
/// `tennis-evaluator predict --json`'s line: for `policy` "point-optimum" or "random" (a generator
/// seeded 0, as the binary's for its first situation), or with `values`, the ten Q-values of a
/// network evaluated elsewhere, greedy over them and named `policy`; against `opponent` (paper,
/// or a style with a table: the exact values are then the best response to it).
#[pyfunction]
#[pyo3(signature = (situation, policy, values=None, opponent="paper"))]
fn predict(
    situation: &str,
    policy: &str,
    values: Option<Vec<f32>>,
    opponent: &str,
) -> PyResult<String> {
    let (situation, skill) = situation_of(situation)?;
    let opponent = opponent.parse::<tennis_sim::Opponent>().map_err(value_error)?;
    let mut advice: Box<dyn Advice> = match (policy, values) {
        (name, Some(values)) => {
            let values: [f32; ACTION_COUNT] = values.try_into().map_err(|v: Vec<f32>| {
                value_error(format!("{} values: give one per action ({ACTION_COUNT})", v.len()))
            })?;
            Box::new(ValuesAdvice { name: name.to_string(), values })
        }
        (POINT_OPTIMUM | "oracle", None) => Box::new(OracleAdvice),
        ("random", None) => Box::new(RandomPolicy::new(0)),
        (other, None) => {
            return Err(value_error(format!(
                "policy {other:?}: use point-optimum, random, or a loaded policy"
            )))
        }
    };
    let prediction = tennis_solve::predictor::predict(advice.as_mut(), &situation, skill, opponent)
        .map_err(value_error)?;
    serde_json::to_string(&prediction).map_err(value_error)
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
    let config = match_config(skill, reward, fatigue, best_of, None, "paper")?;
    let mut state = Match::new(config, derive_seed(&[seed, 0])).map_err(value_error)?;
    let mut observations = vec![state.observation().to_vec()];
    let mut rewards = Vec::new();
    for id in actions {
        let (action, _) =
            checked_action(state.phase(), id, InvalidActionRule::Raise).map_err(value_error)?;
        let outcome = state.step(action).map_err(value_error)?;
        observations.push(state.observation().to_vec());
        rewards.push(outcome.reward);
    }
    Ok((observations, rewards))
}

/// The random policy's match-win rate, serve and return points won, and the steps played, over
/// `matches` matches played in Rust with the sweep's own random policy (for the agreement test,
/// and timed by the bench as the simulator's own rate).
#[pyfunction]
#[pyo3(signature = (skill, matches, seed=0))]
fn rust_random_rates(skill: f64, matches: u64, seed: u64) -> PyResult<(f64, f64, f64, u64)> {
    let config = match_config(skill, "paper", true, 3, None, "paper")?;
    let (mut wins, mut steps, mut serve, mut ret) =
        (0u64, 0u64, tennis_sim::PointTally::default(), tennis_sim::PointTally::default());
    for k in 0..matches {
        let mut state = Match::new(config, derive_seed(&[seed, k])).map_err(value_error)?;
        play_out(&mut state, &mut RandomPolicy::new(derive_seed(&[seed, k, 1])))
            .map_err(value_error)?;
        let stats = state.stats();
        wins += u64::from(stats.agent_won());
        steps += u64::from(stats.steps);
        serve.add(&stats.serve_points.total());
        ret.add(&stats.return_points.total());
    }
    Ok((wins as f64 / matches.max(1) as f64, serve.rate(), ret.rate(), steps))
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Core>()?;
    m.add_class::<VecCore>()?;
    m.add_function(wrap_pyfunction!(oracle_action, m)?)?;
    m.add_function(wrap_pyfunction!(action_regrets, m)?)?;
    m.add_function(wrap_pyfunction!(exact_point_win, m)?)?;
    m.add_function(wrap_pyfunction!(exact_match_win, m)?)?;
    m.add_function(wrap_pyfunction!(solve_game_values, m)?)?;
    m.add_function(wrap_pyfunction!(game_match_win, m)?)?;
    m.add_function(wrap_pyfunction!(playing_observations, m)?)?;
    m.add_function(wrap_pyfunction!(playing_match_win, m)?)?;
    m.add_function(wrap_pyfunction!(observation_masks, m)?)?;
    m.add_function(wrap_pyfunction!(point_states, m)?)?;
    m.add_function(wrap_pyfunction!(situation_observation, m)?)?;
    m.add_function(wrap_pyfunction!(predict, m)?)?;
    m.add_function(wrap_pyfunction!(rust_rollout, m)?)?;
    m.add_function(wrap_pyfunction!(rust_random_rates, m)?)?;
    m.add("OBSERVATION_SIZE", OBSERVATION_SIZE)?;
    // The observation's features by name, in place order, and the largest value the rules give
    // each (None: unbounded).
    m.add("FEATURE_NAMES", Feature::ALL.map(Feature::name).to_vec())?;
    m.add("FEATURE_BOUNDS", Feature::ALL.map(Feature::bound).to_vec())?;
    // The feature-by-feature scale of the `scaled_dueling` networks' inputs.
    m.add("OBSERVATION_SCALE", tennis_sim::OBSERVATION_SCALE.to_vec())?;
    m.add("ACTION_COUNT", ACTION_COUNT)?;
    m.add("ACTION_NAMES", Action::ALL.map(Action::name).to_vec())?;
    Ok(())
}
