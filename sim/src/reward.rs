//! Step rewards: the paper's shaped reward and the two sparse alternatives, as pure functions of
//! the score before the point is recorded.

use crate::action::Action;
use crate::rules::{is_aggressive, paper_reward::*};
use crate::score::Player;
use serde::{Deserialize, Serialize};

/// How a step's reward is computed. The mode is part of every configuration and result.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RewardMode {
    /// The paper's shaped reward.
    #[default]
    Paper,
    /// +1 for a point won, -1 for a point lost, 0 otherwise.
    Points,
    /// +1 or -1 on the step that ends the match, 0 otherwise.
    Match,
}

impl std::str::FromStr for RewardMode {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "paper" => Ok(RewardMode::Paper),
            "points" => Ok(RewardMode::Points),
            "match" => Ok(RewardMode::Match),
            other => Err(format!("unknown reward mode {other:?} (paper, points, match)")),
        }
    }
}

/// What the reward of one shot depends on, read before the score is updated.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ShotResult {
    pub action: Action,
    /// The point's winner, or `None` if the rally continues.
    pub point_winner: Option<Player>,
    /// Real point counts of the current game or tiebreak, agent and opponent.
    pub agent_points: u16,
    pub opponent_points: u16,
    pub agent_serving: bool,
    /// Shots the agent had played in the point before this one.
    pub rally_length: u16,
    /// The shot ended the match, and who won it.
    pub match_winner: Option<Player>,
}

pub fn step_reward(mode: RewardMode, shot: &ShotResult) -> f64 {
    match mode {
        RewardMode::Paper => paper(shot),
        RewardMode::Points => match shot.point_winner {
            Some(Player::Agent) => 1.0,
            Some(Player::Opponent) => -1.0,
            None => 0.0,
        },
        RewardMode::Match => match shot.match_winner {
            Some(Player::Agent) => 1.0,
            Some(Player::Opponent) => -1.0,
            None => 0.0,
        },
    }
}

fn paper(shot: &ShotResult) -> f64 {
    let (pp, op) = (shot.agent_points, shot.opponent_points);
    match shot.point_winner {
        None => RALLY_CONTINUES,
        Some(Player::Agent) => {
            let mut r = POINT_WON;
            if pp >= GAME_POINT || op >= GAME_POINT {
                r += WON_AT_GAME_POINT_EITHER;
            }
            if !shot.agent_serving {
                r += if pp >= GAME_POINT { RETURN_WON_AT_GAME_POINT } else { RETURN_WON };
            } else if pp >= GAME_POINT {
                r += SERVE_WON_AT_GAME_POINT;
            }
            if shot.rally_length > LONG_RALLY {
                r += WON_LONG_RALLY;
            }
            r
        }
        Some(Player::Opponent) => {
            let mut r = POINT_LOST;
            if op >= GAME_POINT {
                r += LOST_AT_OPPONENT_GAME_POINT;
                if shot.agent_serving {
                    r += SERVE_LOST_AT_OPPONENT_GAME_POINT;
                }
            }
            if is_aggressive(shot.action) {
                r += LOST_AGGRESSIVELY;
            }
            r
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use Action::*;
    use Player::{Agent, Opponent};

    fn shot(
        action: Action,
        winner: Option<Player>,
        pp: u16,
        op: u16,
        serving: bool,
        rally: u16,
    ) -> ShotResult {
        ShotResult {
            action,
            point_winner: winner,
            agent_points: pp,
            opponent_points: op,
            agent_serving: serving,
            rally_length: rally,
            match_winner: None,
        }
    }

    fn assert_reward(shot: ShotResult, expected: f64) {
        let got = step_reward(RewardMode::Paper, &shot);
        assert!((got - expected).abs() < 1e-12, "{shot:?}: {got} != {expected}");
    }

    #[test]
    fn rally_continues() {
        assert_reward(shot(RallyNeutral, None, 0, 0, true, 3), 0.05);
        assert_reward(shot(ServeFlatWide, None, 3, 3, true, 0), 0.05);
    }

    #[test]
    fn points_won() {
        // On serve, no game point, short rally: 1.0.
        assert_reward(shot(ServeFlatWide, Some(Agent), 0, 0, true, 0), 1.0);
        // On serve at 40-0: +0.7 (a player on 3) +0.3 (serving, agent on 3).
        assert_reward(shot(ServeFlatT, Some(Agent), 3, 0, true, 0), 2.0);
        // On serve at 0-40: +0.7 only.
        assert_reward(shot(ServeKickBody, Some(Agent), 0, 3, true, 0), 1.7);
        // On return at 0-0: +0.4.
        assert_reward(shot(ReturnBlock, Some(Agent), 0, 0, false, 0), 1.4);
        // On return, agent on 3: +0.7 +0.8.
        assert_reward(shot(ReturnNeutral, Some(Agent), 3, 1, false, 0), 2.5);
        // On return, opponent on 3 only: +0.7 +0.4.
        assert_reward(shot(RallyNeutral, Some(Agent), 2, 3, false, 4), 2.1);
        // Long rally: r > 6 adds 0.4; r = 6 does not.
        assert_reward(shot(DefensiveLob, Some(Agent), 0, 0, true, 7), 1.4);
        assert_reward(shot(DefensiveLob, Some(Agent), 0, 0, true, 6), 1.0);
        // Everything at once, deep in a deuce game on return: 1 + 0.7 + 0.8 + 0.4.
        assert_reward(shot(ApproachNet, Some(Agent), 5, 5, false, 9), 2.9);
    }

    #[test]
    fn points_lost() {
        // Passive loss, no game point: -1.0.
        assert_reward(shot(RallyNeutral, Some(Opponent), 0, 0, true, 2), -1.0);
        // Aggressive loss: +0.2 for each of the five aggressive actions.
        for action in [ServeFlatWide, ServeFlatT, ReturnAggressive, RallyAggressive, ApproachNet] {
            let at = if action.phase() == crate::Phase::Rally { 1 } else { 0 };
            assert_reward(shot(action, Some(Opponent), 0, 0, true, at), -0.8);
        }
        for action in [ServeKickBody, ReturnNeutral, ReturnBlock, RallyNeutral, DefensiveLob] {
            assert_reward(shot(action, Some(Opponent), 0, 0, false, 0), -1.0);
        }
        // Opponent on 3, agent returning: -0.4.
        assert_reward(shot(ReturnBlock, Some(Opponent), 0, 3, false, 0), -1.4);
        // Opponent on 3, agent serving: -0.4 -0.5.
        assert_reward(shot(ServeKickBody, Some(Opponent), 1, 3, true, 0), -1.9);
        // ... with an aggressive action: -1.7.
        assert_reward(shot(ServeFlatWide, Some(Opponent), 4, 4, true, 0), -1.7);
        // Agent on 3 only: no game-point term.
        assert_reward(shot(DefensiveLob, Some(Opponent), 3, 2, true, 5), -1.0);
    }

    #[test]
    fn sparse_modes() {
        let won = shot(RallyNeutral, Some(Agent), 3, 3, true, 4);
        let lost = shot(RallyNeutral, Some(Opponent), 3, 3, true, 4);
        let on = shot(RallyNeutral, None, 3, 3, true, 4);
        assert_eq!(step_reward(RewardMode::Points, &won), 1.0);
        assert_eq!(step_reward(RewardMode::Points, &lost), -1.0);
        assert_eq!(step_reward(RewardMode::Points, &on), 0.0);
        assert_eq!(step_reward(RewardMode::Match, &won), 0.0);
        let match_won = ShotResult { match_winner: Some(Agent), ..won };
        let match_lost = ShotResult { match_winner: Some(Opponent), ..lost };
        assert_eq!(step_reward(RewardMode::Match, &match_won), 1.0);
        assert_eq!(step_reward(RewardMode::Match, &match_lost), -1.0);
        assert_eq!(
            step_reward(RewardMode::Paper, &match_won),
            step_reward(RewardMode::Paper, &won)
        );
    }
}
