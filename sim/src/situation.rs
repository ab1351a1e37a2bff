//! A match situation given from outside (the predictor's question, the start of a demo): the
//! score, who serves, the rally and the players' state; checked to be one the rules can reach
//! before a `Match` is placed in it (`Match::at`).

use crate::config::ConfigError;
use crate::court::BallDepth;
use crate::rules::{GAME_POINTS, MAX_FATIGUE, SET_GAMES, TIEBREAK_POINTS, WIN_MARGIN};
use crate::score::{serve_passed_on, BestOf, Player};
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// Where a match stands before the agent's next shot. Counts are agent first.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Situation {
    /// The agent serves this point.
    pub agent_serving: bool,
    /// Points of the current game or tiebreak as really counted (deuce after 40-40 is 3-3,
    /// 4-4, ...; `game_points` reads "40-30" and "AD-40").
    pub points: [u16; 2],
    /// Games of the current set; 6-6 is a tiebreak.
    pub games: [u8; 2],
    pub sets: [u8; 2],
    /// Agent shots of this point that kept the rally going: 0 is the serve or the return.
    pub rally_length: u16,
    pub agent_at_net: bool,
    /// The opponent stands at the net (a playing opponent only: the paper's never moves).
    #[serde(default)]
    pub opponent_at_net: bool,
    pub ball_depth: BallDepth,
    /// Agent and opponent fatigue, each in [0, 1].
    pub fatigue: [f64; 2],
}

impl Default for Situation {
    /// The first point of a match.
    fn default() -> Situation {
        Situation {
            agent_serving: true,
            points: [0; 2],
            games: [0; 2],
            sets: [0; 2],
            rally_length: 0,
            agent_at_net: false,
            opponent_at_net: false,
            ball_depth: BallDepth::Neutral,
            fatigue: [0.0; 2],
        }
    }
}

/// Why a situation cannot occur.
#[derive(Debug, Error, PartialEq)]
pub enum SituationError {
    #[error("game score {0:?}: use two of 0, 15, 30, 40, AD joined by '-' (such as 40-30)")]
    GameScoreSyntax(String),
    #[error("game score {0}: an advantage needs the other player on 40")]
    Advantage(String),
    #[error("sets {0}-{1}: in a best of {2} match a player with {3} sets has already won")]
    SetsOver(u8, u8, u8, u8),
    #[error("games {0}-{1}: the set is already over (a set ends at 6 games with a lead of 2, or by the tiebreak at 6-6)")]
    SetOver(u8, u8),
    #[error("points {0}-{1}: the {2} is already over (it ends at {3} points with a lead of 2)")]
    GameOver(u16, u16, &'static str, u16),
    #[error("the agent {0} at games {1}-{2} of the first set, but the agent serves the first game and service alternates")]
    WrongServer(&'static str, u8, u8),
    #[error("the agent at the net at rally length {0}: serve, return and the first rally shot are played from the baseline")]
    NetTooEarly(u16),
    #[error("the opponent at the net at rally length 0: the serve and the return are played from the baseline")]
    OpponentNetTooEarly,
    #[error("the opponent at the net: the paper's opponent never moves (give a playing opponent)")]
    OpponentNeverMoves,
    #[error("a {0:?} ball at rally length {1}: the ball is deep only after an aggressive rally shot, an approach or a lob, and never short")]
    Depth(BallDepth, u16),
    #[error("the agent at the net at rally length 2 with a {0:?} ball: the approach that took it there plays the ball deep")]
    ApproachDepth(BallDepth),
    #[error("fatigue {0}: fatigue is in [0, {MAX_FATIGUE}]")]
    Fatigue(f64),
    #[error("fatigue {0}: the match is played with fatigue off")]
    FatigueOff(f64),
    #[error(transparent)]
    Config(#[from] ConfigError),
}

/// Reads a game score as shown ("0", "15", "30", "40", "AD" for each player) into point counts.
pub fn game_points(score: &str) -> Result<[u16; 2], SituationError> {
    let syntax = || SituationError::GameScoreSyntax(score.to_string());
    let (a, b) = score.split_once('-').ok_or_else(syntax)?;
    let count = |s: &str| match s.trim().to_ascii_uppercase().as_str() {
        "0" | "LOVE" => Ok(0),
        "15" => Ok(1),
        "30" => Ok(2),
        "40" => Ok(3),
        "AD" | "A" => Ok(4),
        _ => Err(syntax()),
    };
    let points = [count(a)?, count(b)?];
    let advantage_without_forty = points.contains(&4) && !points.contains(&3);
    if advantage_without_forty || points == [4, 4] {
        return Err(SituationError::Advantage(score.to_string()));
    }
    Ok(points)
}

impl Situation {
    pub fn in_tiebreak(&self) -> bool {
        self.games == [SET_GAMES; 2]
    }

    /// Who served the first point of the current game or tiebreak.
    pub(crate) fn game_server(&self) -> Player {
        let point_server = if self.agent_serving { Player::Agent } else { Player::Opponent };
        let played = self.points[0] + self.points[1];
        if serve_passed_on(self.in_tiebreak(), played) {
            point_server.other()
        } else {
            point_server
        }
    }

    /// Checks that the rules can reach this situation in a match of `best_of` sets with fatigue
    /// on or off.
    pub fn validate(&self, best_of: BestOf, fatigue: bool) -> Result<(), SituationError> {
        let sets_to_win = best_of.sets_to_win();
        let [sa, so] = self.sets;
        if sa >= sets_to_win || so >= sets_to_win {
            return Err(SituationError::SetsOver(sa, so, best_of.max_sets() as u8, sets_to_win));
        }
        let [ga, go] = self.games;
        let (high, low) = (ga.max(go), ga.min(go));
        if high > SET_GAMES || (high == SET_GAMES && high - low >= WIN_MARGIN as u8) {
            return Err(SituationError::SetOver(ga, go));
        }
        let [pa, po] = self.points;
        let (target, name) =
            if self.in_tiebreak() { (TIEBREAK_POINTS, "tiebreak") } else { (GAME_POINTS, "game") };
        if pa.max(po) >= target && pa.abs_diff(po) >= WIN_MARGIN {
            return Err(SituationError::GameOver(pa, po, name, target));
        }
        // In the first set the games played fix who serves: the agent serves game one.
        if self.sets == [0, 0] {
            let agent_serves_game = (u16::from(ga) + u16::from(go)) % 2 == 0;
            if agent_serves_game != (self.game_server() == Player::Agent) {
                let serving = if self.agent_serving { "serving" } else { "returning" };
                return Err(SituationError::WrongServer(serving, ga, go));
            }
        }
        if self.agent_at_net && self.rally_length < 2 {
            return Err(SituationError::NetTooEarly(self.rally_length));
        }
        if self.opponent_at_net && self.rally_length == 0 {
            return Err(SituationError::OpponentNetTooEarly);
        }
        let depth_reachable = match self.ball_depth {
            BallDepth::Neutral => true,
            BallDepth::Deep => self.rally_length >= 2,
            BallDepth::Short => false,
        };
        if !depth_reachable {
            return Err(SituationError::Depth(self.ball_depth, self.rally_length));
        }
        if self.agent_at_net && self.rally_length == 2 && self.ball_depth != BallDepth::Deep {
            return Err(SituationError::ApproachDepth(self.ball_depth));
        }
        for &f in &self.fatigue {
            if !(0.0..=MAX_FATIGUE).contains(&f) {
                return Err(SituationError::Fatigue(f));
            }
            if !fatigue && f != 0.0 {
                return Err(SituationError::FatigueOff(f));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn game_scores_read_as_point_counts() {
        assert_eq!(game_points("40-30"), Ok([3, 2]));
        assert_eq!(game_points("0-15"), Ok([0, 1]));
        assert_eq!(game_points("AD-40"), Ok([4, 3]));
        assert_eq!(game_points("40-ad"), Ok([3, 4]));
        assert!(matches!(game_points("AD-30"), Err(SituationError::Advantage(_))));
        assert!(matches!(game_points("50-30"), Err(SituationError::GameScoreSyntax(_))));
        assert!(matches!(game_points("40"), Err(SituationError::GameScoreSyntax(_))));
    }

    fn valid(situation: &Situation) -> Result<(), SituationError> {
        situation.validate(BestOf::Three, true)
    }

    #[test]
    fn reachable_situations_pass() {
        let first = Situation::default();
        assert_eq!(valid(&first), Ok(()));
        let deuce_in_game_two =
            Situation { agent_serving: false, points: [5, 5], games: [1, 0], ..first.clone() };
        assert_eq!(valid(&deuce_in_game_two), Ok(()));
        let net_rally = Situation {
            rally_length: 2,
            agent_at_net: true,
            ball_depth: BallDepth::Deep,
            sets: [1, 0],
            agent_serving: false,
            fatigue: [0.3, 0.2],
            ..first.clone()
        };
        assert_eq!(valid(&net_rally), Ok(()));
        // Tiebreak of the first set: the agent served game one, so it serves the tiebreak's
        // first point, then the opponent serves points two and three.
        let tiebreak = Situation { games: [6, 6], points: [1, 0], agent_serving: false, ..first };
        assert_eq!(valid(&tiebreak), Ok(()));
        assert_eq!(valid(&Situation { points: [2, 1], agent_serving: true, ..tiebreak }), Ok(()));
    }

    #[test]
    fn unreachable_situations_are_refused() {
        let first = Situation::default();
        let cases = [
            Situation { sets: [2, 0], ..first.clone() },
            Situation { games: [6, 4], ..first.clone() },
            Situation { games: [7, 5], ..first.clone() },
            Situation { points: [5, 3], ..first.clone() },
            Situation { games: [6, 6], points: [7, 5], ..first.clone() },
            Situation { agent_serving: false, ..first.clone() },
            Situation { rally_length: 1, agent_at_net: true, ..first.clone() },
            Situation { rally_length: 1, ball_depth: BallDepth::Deep, ..first.clone() },
            Situation { rally_length: 5, ball_depth: BallDepth::Short, ..first.clone() },
            Situation { rally_length: 2, agent_at_net: true, ..first.clone() },
            Situation { opponent_at_net: true, ..first.clone() },
            Situation { fatigue: [1.5, 0.0], ..first.clone() },
        ];
        for case in &cases {
            assert!(valid(case).is_err(), "{case:?} was accepted");
        }
        assert_eq!(
            Situation { fatigue: [0.1, 0.0], ..first.clone() }.validate(BestOf::Three, false),
            Err(SituationError::FatigueOff(0.1))
        );
        assert!(Situation { sets: [1, 0], ..first }.validate(BestOf::One, true).is_err());
    }

    #[test]
    fn a_match_placed_in_a_situation_observes_it_and_plays_on() {
        use crate::{Match, MatchConfig, Policy, RandomPolicy};
        let config = MatchConfig::evaluation(0.9);
        // Placed at the start, a match plays exactly as a new one.
        let mut fresh = Match::new(config, 3).unwrap();
        let mut placed = Match::at(config, &Situation::default(), 3).unwrap();
        let mut policy = RandomPolicy::new(5);
        while !fresh.is_over() {
            assert_eq!(fresh.observation(), placed.observation());
            let action = policy.select_action(&fresh);
            assert_eq!(fresh.step(action), placed.step(action));
        }
        assert!(placed.is_over());
        let situation = Situation {
            agent_serving: false,
            points: [4, 3],
            games: [3, 2],
            sets: [1, 1],
            rally_length: 3,
            agent_at_net: true,
            opponent_at_net: false,
            ball_depth: BallDepth::Neutral,
            fatigue: [0.25, 0.5],
        };
        let state = Match::at(config, &situation, 1).unwrap();
        let observation = state.observation();
        assert_eq!(&observation[..11], &[4.0, 3.0, 3.0, 2.0, 1.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0]);
        assert_eq!(&observation[11..], &[0.25, 0.5, 1.0, 3.0, 2.0, 0.0, 1.0]);
        assert!(state.is_pressure_point());
        assert!(Match::at(MatchConfig::evaluation(1.5), &situation, 1).is_err());
    }
}
