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

use crate::action::{Action, Phase};
use crate::config::MatchConfig;
use crate::court::{BallDepth, Court, Position};
use crate::decisions::STATIONARY_RALLY;
use crate::observation::Observation;
use crate::score::{BestOf, Player, Score};
use crate::shot::{shot_odds, ShotContext};
use crate::tennis_match::Match;
use std::collections::HashMap;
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

/// A score as the chain keys it: long deuces and long tiebreaks folded onto equivalent scores.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
struct ScoreKey {
    points: [u16; 2],
    games: [u8; 2],
    sets: [u8; 2],
    game_server: Player,
    winner: Option<Player>,
}

fn fold(score: &Score) -> Score {
    if score.is_over() {
        return score.clone();
    }
    let mut points = [score.points(Player::Agent), score.points(Player::Opponent)];
    // Two points off each side in a tiebreak keep the server and the court side; one in a game.
    let (floor, step) = if score.in_tiebreak() { (8, 2) } else { (4, 1) };
    while points[0] >= floor && points[1] >= floor {
        points = [points[0] - step, points[1] - step];
    }
    let games = [score.games(Player::Agent), score.games(Player::Opponent)];
    let sets = [score.sets(Player::Agent), score.sets(Player::Opponent)];
    Score::at(score.best_of(), points, games, sets, score.game_server())
}

fn key(score: &Score) -> ScoreKey {
    ScoreKey {
        points: [score.points(Player::Agent), score.points(Player::Opponent)],
        games: [score.games(Player::Agent), score.games(Player::Opponent)],
        sets: [score.sets(Player::Agent), score.sets(Player::Opponent)],
        game_server: score.game_server(),
        winner: score.winner(),
    }
}

/// One score of the chain: its successors after a point won and lost, and the policy's choice in
/// each of its rally states.
struct ScoreState {
    score: Score,
    won: usize,
    lost: usize,
    choices: Vec<Action>,
}

/// A policy's choices in every state of a match of `best_of` sets, asked once; valued at any
/// skill afterwards (the observation does not show the skill).
pub struct PolicyTable {
    best_of: BestOf,
    states: Vec<ScoreState>,
    fatigue: f32,
}

impl PolicyTable {
    pub fn build(
        policy: &mut dyn ObservationPolicy,
        best_of: BestOf,
        fatigue: f32,
    ) -> Result<PolicyTable, PolicyValueError> {
        let mut index: HashMap<ScoreKey, usize> = HashMap::new();
        let mut states: Vec<ScoreState> = Vec::new();
        let mut add = |score: Score, states: &mut Vec<ScoreState>| -> usize {
            *index.entry(key(&score)).or_insert_with(|| {
                states.push(ScoreState { score, won: 0, lost: 0, choices: Vec::new() });
                states.len() - 1
            })
        };
        let start = add(Score::new(best_of), &mut states);
        debug_assert_eq!(start, 0);
        let mut next = 0;
        while next < states.len() {
            if !states[next].score.is_over() {
                for winner in [Player::Agent, Player::Opponent] {
                    let mut score = states[next].score.clone();
                    score.award_point(winner);
                    let child = add(fold(&score), &mut states);
                    match winner {
                        Player::Agent => states[next].won = child,
                        Player::Opponent => states[next].lost = child,
                    }
                }
            }
            next += 1;
        }
        let mut table = PolicyTable { best_of, states, fatigue };
        table.ask(policy)?;
        Ok(table)
    }

    pub fn best_of(&self) -> BestOf {
        self.best_of
    }

    /// Asks the policy in every rally state of every score that is still being played.
    fn ask(&mut self, policy: &mut dyn ObservationPolicy) -> Result<(), PolicyValueError> {
        let config = MatchConfig { fatigue: false, ..MatchConfig::evaluation(0.5) };
        let fatigue = [f64::from(self.fatigue); 2];
        let playing: Vec<usize> =
            (0..self.states.len()).filter(|&i| !self.states[i].score.is_over()).collect();
        let mut observations = Vec::with_capacity(playing.len() * RALLY_STATES);
        let mut phases = Vec::with_capacity(playing.len() * RALLY_STATES);
        for &i in &playing {
            let score = &self.states[i].score;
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
        if actions.len() != observations.len() {
            return Err(PolicyValueError::WrongCount {
                given: actions.len(),
                asked: observations.len(),
            });
        }
        for (&action, &phase) in actions.iter().zip(&phases) {
            if action.phase() != phase {
                return Err(PolicyValueError::InvalidAction { action, phase });
            }
        }
        for (chunk, &i) in actions.chunks(RALLY_STATES).zip(&playing) {
            self.states[i].choices = chunk.to_vec();
        }
        Ok(())
    }

    /// The probability of winning the point from each score, by the policy's choices.
    fn point_wins(&self, skill: f64) -> Vec<f64> {
        self.states
            .iter()
            .map(|state| {
                if state.score.is_over() {
                    return 0.0;
                }
                point_win(&state.choices, skill, state.score.is_pressure_point())
            })
            .collect()
    }

    /// The policy's exact probabilities at `skill`.
    pub fn value(&self, skill: f64) -> PolicyValue {
        let point = self.point_wins(skill);
        let mut win: Vec<f64> = (self.states.iter())
            .map(|s| match s.score.winner() {
                Some(Player::Agent) => 1.0,
                Some(Player::Opponent) => 0.0,
                None => 0.5,
            })
            .collect();
        // The chain's only cycles are deuces and long tiebreaks, which end with probability at
        // least that of two points in a row: the sweeps converge geometrically.
        for _ in 0..100_000 {
            let mut change: f64 = 0.0;
            for (i, state) in self.states.iter().enumerate() {
                if state.score.is_over() {
                    continue;
                }
                let value = point[i] * win[state.won] + (1.0 - point[i]) * win[state.lost];
                change = change.max((value - win[i]).abs());
                win[i] = value;
            }
            if change < 1e-15 {
                break;
            }
        }
        // Four points won from the start: love in the second game, which the opponent serves.
        let second_game = (0..4).fold(0, |i, _| self.states[i].won);
        PolicyValue {
            skill,
            fatigue: self.fatigue,
            match_win: win[0],
            serve_point: point[0],
            return_point: point[second_game],
        }
    }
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
