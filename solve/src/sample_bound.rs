//! How much data each decision needs. For every decision state of the point model: the margin by
//! which the optimum's action beats the runner-up, and how well an ideal learner could tell them
//! apart from the training matches' samples of each. The ideal learner knows every later value
//! exactly and only estimates each action's value as the mean of its samples' targets (won: 1,
//! lost: 0, rally goes on: the next state's exact value). Valuing each state from its own samples
//! gives the first bound; pooling every state of a decision kind (the serve, the return, rally
//! shots at the baseline or at the net) as if they were one, the second: a network that shares
//! what it learns between like states lies between the two, and no learner that values a kind
//! from its samples does better than the pooled bound. Samples per match are counted in training
//! matches (fatigue on, truncated as training is) played epsilon-greedily around the optimum.

use crate::oracle::{OraclePolicy, PointModel};
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use std::collections::BTreeMap;
use tennis_sim::action::{Action, Phase};
use tennis_sim::config::MatchConfig;
use tennis_sim::decisions::{DecisionKind, DecisionState, DecisionTally};
use tennis_sim::policy::{play_out, Policy, RandomPolicy};
use tennis_sim::seed::Stream;
use tennis_sim::tennis_match::Match;

/// One action's samples at a decision state: how many a training match gives, and the spread of
/// their targets.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ActionSamples {
    pub action: Action,
    /// Its exact value (the point-win probability).
    pub value: f64,
    pub per_match: f64,
    /// The standard deviation of one sample's target.
    pub spread: f64,
}

/// A decision state's best action against its runner-up.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DecisionBound {
    pub phase: Phase,
    pub state: DecisionState,
    pub best: ActionSamples,
    pub runner_up: ActionSamples,
    /// Decisions made in this state per training match.
    pub visits_per_match: f64,
}

impl DecisionBound {
    /// The point-win probability the runner-up gives up.
    pub fn margin(&self) -> f64 {
        self.best.value - self.runner_up.value
    }

    /// The margin in standard errors of the ideal learner's estimate of it after `matches`.
    pub fn z(&self, matches: f64) -> f64 {
        let variance = |a: &ActionSamples| a.spread * a.spread / (a.per_match * matches);
        self.margin() / (variance(&self.best) + variance(&self.runner_up)).sqrt()
    }

    /// The probability that the ideal learner ranks the runner-up first after `matches`
    /// (normal approximation).
    pub fn error_probability(&self, matches: f64) -> f64 {
        normal_tail(self.z(matches))
    }

    /// The training matches after which the margin is `z` standard errors.
    pub fn matches_for(&self, z: f64) -> f64 {
        z * z / (self.z(1.0) * self.z(1.0))
    }
}

/// The optimum, exploring with probability `epsilon` uniformly over the valid actions (the
/// actors' behaviour once their network plays the optimum).
struct ExploringOracle {
    oracle: OraclePolicy,
    random: RandomPolicy,
    rng: Xoshiro256PlusPlus,
    epsilon: f64,
}

impl Policy for ExploringOracle {
    fn select_action(&mut self, state: &Match) -> Action {
        if self.rng.random::<f64>() < self.epsilon {
            self.random.select_action(state)
        } else {
            self.oracle.select_action(state)
        }
    }
}

/// Every reached decision state's bound at opponent skill `skill`, from `probe_matches` training
/// matches played epsilon-greedily around the optimum; in the order of the states.
pub fn decision_bounds(
    skill: f64,
    epsilon: f64,
    probe_matches: u64,
    seed: u64,
) -> Vec<DecisionBound> {
    let mut policy = ExploringOracle {
        oracle: OraclePolicy::new(skill),
        random: RandomPolicy::new(Stream::Exploration.seed(seed, &[0])),
        rng: Xoshiro256PlusPlus::seed_from_u64(Stream::Exploration.seed(seed, &[1])),
        epsilon,
    };
    let mut tally = DecisionTally::default();
    for index in 0..probe_matches {
        let mut state =
            Match::new(MatchConfig::training(skill), Stream::Match.seed(seed, &[index]))
                .expect("a valid training configuration");
        play_out(&mut state, &mut policy).expect("the policies play valid actions");
        tally.add(state.decisions());
    }
    let mut counts: BTreeMap<(DecisionState, usize), u64> = BTreeMap::new();
    for (state, action, count) in tally.iter() {
        counts.insert((state, action.id()), count);
    }
    let model = policy.oracle.model();
    let mut states: Vec<(Phase, DecisionState)> =
        tally.iter().map(|(state, action, _)| (action.phase(), state)).collect();
    states.dedup();
    states
        .into_iter()
        .map(|(phase, state)| {
            let mut samples: Vec<ActionSamples> = phase
                .actions()
                .iter()
                .map(|&action| {
                    let count = counts.get(&(state, action.id())).copied().unwrap_or(0);
                    action_samples(model, state, action, count as f64 / probe_matches as f64)
                })
                .collect();
            samples.sort_by(|a, b| b.value.total_cmp(&a.value));
            let (best, runner_up) = (samples[0], samples[1]);
            DecisionBound {
                phase,
                state,
                best,
                runner_up,
                visits_per_match: samples.iter().map(|a| a.per_match).sum(),
            }
        })
        .collect()
}

fn action_samples(
    model: &PointModel,
    state: DecisionState,
    action: Action,
    per_match: f64,
) -> ActionSamples {
    let (odds, next) = model.action_outcomes(state, action);
    let value = odds.win + odds.carry_on() * next;
    let second_moment = odds.win + odds.carry_on() * next * next;
    ActionSamples { action, value, per_match, spread: (second_moment - value * value).sqrt() }
}

/// The margin in standard errors of an ideal learner that pools every state of `kind` after
/// `matches` (independent estimates of one sign combine as their z's squared add), and the
/// probability that it ranks the runner-up first; `None` where no state of the kind was reached.
pub fn pooled(bounds: &[DecisionBound], kind: DecisionKind, matches: f64) -> Option<(f64, f64)> {
    let of_kind: Vec<&DecisionBound> =
        bounds.iter().filter(|b| DecisionKind::of(b.phase, b.state.agent_at_net) == kind).collect();
    if of_kind.is_empty() {
        return None;
    }
    let z = of_kind.iter().map(|b| b.z(matches).powi(2)).sum::<f64>().sqrt();
    Some((z, normal_tail(z)))
}

/// The probability that a standard normal exceeds `z`.
fn normal_tail(z: f64) -> f64 {
    0.5 * libm::erfc(z / std::f64::consts::SQRT_2)
}

/// The expected regret per decision after `matches` (point-win probability) of the ideal learner
/// that values each state separately: each state's margin times the chance it ranks the
/// runner-up first, weighted by the state's visits.
pub fn expected_regret(bounds: &[DecisionBound], matches: f64) -> f64 {
    let visits: f64 = bounds.iter().map(|b| b.visits_per_match).sum();
    bounds
        .iter()
        .map(|b| b.visits_per_match * b.margin() * b.error_probability(matches))
        .sum::<f64>()
        / visits
}
