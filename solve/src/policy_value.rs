//! The exact value of a deterministic policy that reads observations (a trained network, say),
//! over the fatigue-free model: the policy is asked once in every state a match can reach (every
//! score, and every rally state of a point: rally length up to the stationary tail, where the
//! agent stands, the ball's depth), its point-win probability in each score follows by dynamic
//! programming over the rally, and its match-win by a Markov chain over the scores. No sampling.
//!
//! The observations show both players at one fatigue (`fatigue`): the odds depend on the
//! difference only, 0 here, but a network reads the values. Rally lengths past the stationary
//! tail are asked at its first length (16), and tiebreak points past 7-7 at the equivalent score
//! two points lower (same server and court side): the only approximations.

use crate::score_chain::ScoreChain;
use tennis_sim::action::{Action, Phase};
use tennis_sim::config::MatchConfig;
use tennis_sim::court::{BallDepth, Court, Position};
use tennis_sim::decisions::STATIONARY_RALLY;
use tennis_sim::observation::Observation;
use tennis_sim::score::BestOf;
use tennis_sim::shot::{shot_odds, ShotContext};
use tennis_sim::tennis_match::Match;
use thiserror::Error;

/// A deterministic policy asked in batches: one action per observation.
pub trait ObservationPolicy {
    fn choose(&mut self, observations: &[Observation]) -> Vec<Action>;
}

#[derive(Debug, Error, PartialEq, Eq)]
pub enum PolicyValueError {
    #[error("the policy chose {action} where the {phase} phase's actions are valid")]
    InvalidAction { action: Action, phase: Phase },
    #[error("the policy gave {given} actions for {asked} observations")]
    WrongCount { given: usize, asked: usize },
}

/// The exact probabilities of a policy at one skill.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PolicyValue {
    pub skill: f64,
    /// The fatigue both players were shown.
    pub fatigue: f32,
    pub match_win: f64,
    /// The point won on serve at love in the match's first game, and on return at love in its
    /// second.
    pub serve_point: f64,
    pub return_point: f64,
}

const TAIL: u16 = STATIONARY_RALLY;
/// The rally states of a point after the first shot: (agent at the net, deep ball).
const COURTS: [Court; 4] = [
    Court { agent: Position::Baseline, opponent: Position::Baseline, depth: BallDepth::Neutral },
    Court { agent: Position::Baseline, opponent: Position::Baseline, depth: BallDepth::Deep },
    Court { agent: Position::Net, opponent: Position::Baseline, depth: BallDepth::Neutral },
    Court { agent: Position::Net, opponent: Position::Baseline, depth: BallDepth::Deep },
];
/// Rally states per score: the first shot, then every court at rally lengths 1 to `TAIL`.
const RALLY_STATES: usize = 1 + TAIL as usize * COURTS.len();

fn court_index(court: Court) -> usize {
    2 * usize::from(court.agent == Position::Net) + usize::from(court.depth == BallDepth::Deep)
}

fn rally_index(rally_length: u16, court: Court) -> usize {
    match rally_length {
        0 => 0,
        r => 1 + (usize::from(r.min(TAIL)) - 1) * COURTS.len() + court_index(court),
    }
}

/// A policy's choices in every state of a match of `best_of` sets, asked once; valued at any
/// skill afterwards (the observation does not show the skill).
pub struct PolicyTable {
    chain: ScoreChain,
    /// The policy's choices in each rally state (`rally_index` order) of each score still played.
    choices: Vec<Vec<Action>>,
    fatigue: f32,
}

impl PolicyTable {
    pub fn build(
        policy: &mut dyn ObservationPolicy,
        best_of: BestOf,
        fatigue: f32,
    ) -> Result<PolicyTable, PolicyValueError> {
        let chain = ScoreChain::new(best_of);
        let choices = vec![Vec::new(); chain.len()];
        let mut table = PolicyTable { chain, choices, fatigue };
        table.ask(policy)?;
        Ok(table)
    }

    pub fn best_of(&self) -> BestOf {
        self.chain.best_of()
    }

    /// Asks the policy in every rally state of every score that is still being played.
    fn ask(&mut self, policy: &mut dyn ObservationPolicy) -> Result<(), PolicyValueError> {
        let config = MatchConfig { fatigue: false, ..MatchConfig::evaluation(0.5) };
        let fatigue = [f64::from(self.fatigue); 2];
        let playing = self.chain.playing();
        let mut observations = Vec::with_capacity(playing.len() * RALLY_STATES);
        let mut phases = Vec::with_capacity(playing.len() * RALLY_STATES);
        for &i in &playing {
            let score = self.chain.score(i);
            let mut place = |rally_length: u16, court: Court| {
                let state = Match::placed(config, score.clone(), rally_length, court, fatigue)
                    .expect("a valid configuration");
                observations.push(state.observation());
                phases.push(state.phase());
            };
            place(0, Court::POINT_START);
            for rally_length in 1..=TAIL {
                for court in COURTS {
                    place(rally_length, court);
                }
            }
        }
        let actions = policy.choose(&observations);
        check_choices(&actions, &phases)?;
        for (chunk, &i) in actions.chunks(RALLY_STATES).zip(&playing) {
            self.choices[i] = chunk.to_vec();
        }
        Ok(())
    }

    /// The policy's exact probabilities at `skill`.
    pub fn value(&self, skill: f64) -> PolicyValue {
        let point: Vec<f64> = (0..self.chain.len())
            .map(|i| {
                let score = self.chain.score(i);
                if score.is_over() {
                    return 0.0;
                }
                point_win(&self.choices[i], skill, score.is_pressure_point())
            })
            .collect();
        let win = self.chain.match_wins(&point);
        // Four points won from the start: love in the second game, which the opponent serves.
        let second_game = self.chain.after_points_won(4);
        PolicyValue {
            skill,
            fatigue: self.fatigue,
            match_win: win[0],
            serve_point: point[0],
            return_point: point[second_game],
        }
    }
}

/// A policy's answers checked against the questions: one valid action per observation.
pub(crate) fn check_choices(actions: &[Action], phases: &[Phase]) -> Result<(), PolicyValueError> {
    if actions.len() != phases.len() {
        return Err(PolicyValueError::WrongCount { given: actions.len(), asked: phases.len() });
    }
    for (&action, &phase) in actions.iter().zip(phases) {
        if action.phase() != phase {
            return Err(PolicyValueError::InvalidAction { action, phase });
        }
    }
    Ok(())
}

/// The point-win probability of a point whose rally states the policy answers with `choices`
/// (`rally_index` order), at `skill`, on a pressure point or not.
fn point_win(choices: &[Action], skill: f64, pressure: bool) -> f64 {
    let odds = |action: Action, rally_length: u16, court: Court| {
        let context = ShotContext {
            skill,
            fatigue_difference: 0.0,
            pressure,
            rally_length,
            agent_at_net: court.agent == Position::Net,
            opponent_at_net: court.opponent == Position::Net,
            facing_deep: false,
        };
        shot_odds(action, &context)
    };
    let mut value = [[0.0f64; 4]; TAIL as usize + 1];
    // The stationary tail by value iteration: every shot ends the point with probability at
    // least 0.11, so it contracts.
    for _ in 0..10_000 {
        let mut change: f64 = 0.0;
        for court in COURTS {
            let action = choices[rally_index(TAIL, court)];
            let o = odds(action, TAIL, court);
            let next = value[TAIL as usize][court_index(court.after(action))];
            let v = o.win + o.carry_on() * next;
            change = change.max((v - value[TAIL as usize][court_index(court)]).abs());
            value[TAIL as usize][court_index(court)] = v;
        }
        if change < 1e-15 {
            break;
        }
    }
    for rally_length in (1..TAIL).rev() {
        for court in COURTS {
            let action = choices[rally_index(rally_length, court)];
            let o = odds(action, rally_length, court);
            let next = value[rally_length as usize + 1][court_index(court.after(action))];
            value[rally_length as usize][court_index(court)] = o.win + o.carry_on() * next;
        }
    }
    let first = choices[0];
    let o = odds(first, 0, Court::POINT_START);
    o.win + o.carry_on() * value[1][court_index(Court::POINT_START.after(first))]
}
