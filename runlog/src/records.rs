//! The schemas of a run's files that more than one process reads: a `train.jsonl` line, the
//! rules part of `config.json`, and the progress a checkpoint's sidecar records. Each writer
//! serialises and each reader parses the same type.

use serde::{Deserialize, Serialize};
use tennis_sim::{BestOf, RewardMode};

/// One line of `train.jsonl`: one finished training match.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MatchRecord {
    pub r#match: u64,
    pub skill: f64,
    #[serde(rename = "return")]
    pub episode_return: f64,
    pub steps: u32,
    pub won: bool,
    pub truncated: bool,
    pub epsilon: f64,
    /// Mean TD loss over the match's updates (none before training starts).
    pub mean_loss: Option<f64>,
    pub updates: u64,
    pub global_steps: u64,
    pub win_rate_100: f64,
    /// Wall-clock fields: they differ from run to run.
    pub steps_per_second: f64,
    pub wall_seconds: f64,
}

/// The rules of a run's matches: the fields of `config.json` (the learner's `TrainConfig`) that
/// say how its matches are played and rewarded.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
pub struct MatchRules {
    pub best_of: BestOf,
    pub reward_mode: RewardMode,
    pub fatigue: bool,
}

/// How far a checkpoint's run had come: fields of the learner's record in the sidecar.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
pub struct CheckpointProgress {
    pub matches: u64,
    pub updates: u64,
}
