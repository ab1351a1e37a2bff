//! Per-match statistics: what the evaluator aggregates and the learner logs.

use crate::action::{Action, ACTION_COUNT};
use crate::score::Player;
use serde::{Deserialize, Serialize};

/// Points won out of points played.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct PointTally {
    pub won: u64,
    pub played: u64,
}

impl PointTally {
    pub fn record(&mut self, won: bool) {
        self.played += 1;
        self.won += u64::from(won);
    }

    pub fn add(&mut self, other: &PointTally) {
        self.won += other.won;
        self.played += other.played;
    }

    /// Fraction won, or NaN when nothing was played.
    pub fn rate(&self) -> f64 {
        self.won as f64 / self.played as f64
    }
}

/// Points on serve or on return, split into normal and pressure points (both players on at least
/// three points), which the shot model treats differently.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct PointSplit {
    pub normal: PointTally,
    pub pressure: PointTally,
}

impl PointSplit {
    pub fn record(&mut self, pressure: bool, won: bool) {
        if pressure {
            self.pressure.record(won);
        } else {
            self.normal.record(won);
        }
    }

    pub fn add(&mut self, other: &PointSplit) {
        self.normal.add(&other.normal);
        self.pressure.add(&other.pressure);
    }

    pub fn total(&self) -> PointTally {
        let mut total = self.normal;
        total.add(&self.pressure);
        total
    }
}

/// Everything recorded about one match.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct MatchStats {
    /// Agent shots played.
    pub steps: u32,
    /// Sum of rewards, plus the truncation penalty if the match was truncated.
    pub episode_return: f64,
    pub truncated: bool,
    /// The winner by the rules, or for a truncated match the one ahead (`None` when level).
    pub winner: Option<Player>,
    pub serve_points: PointSplit,
    pub return_points: PointSplit,
    /// Games won by the agent and by the opponent over the whole match, tiebreaks included.
    pub games: [u32; 2],
    /// Normal games the agent served and received, and tiebreaks, won by the agent.
    pub service_games: PointTally,
    pub return_games: PointTally,
    pub tiebreaks: PointTally,
    /// Games of each finished set, agent first.
    pub sets: Vec<[u8; 2]>,
    /// How often each action was played, by action id.
    pub action_counts: [u64; ACTION_COUNT],
}

impl MatchStats {
    pub fn agent_won(&self) -> bool {
        self.winner == Some(Player::Agent)
    }

    pub fn record_action(&mut self, action: Action) {
        self.action_counts[action.id()] += 1;
    }
}
