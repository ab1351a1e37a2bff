//! Every hyperparameter of a training run in one struct, each defaulting to the paper's value.

use crate::schedule::{Curriculum, EpsilonSchedule};
use serde::{Deserialize, Serialize};
use tennis_dqn::UpdateConfig;
use tennis_sim::{BestOf, MatchConfig, RewardMode};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrainConfig {
    pub seed: u64,
    /// Training matches (episodes).
    pub matches: u64,
    /// Agent shots after which a training match is truncated.
    pub max_steps: u32,
    pub curriculum: Curriculum,
    pub epsilon: EpsilonSchedule,
    pub replay_capacity: usize,
    pub batch_size: usize,
    /// Training starts once the buffer holds this many transitions.
    pub learning_starts: usize,
    /// Gradient steps per environment step (the paper: one).
    pub replay_ratio: f64,
    /// The target network is a hard copy of the online one every this many matches.
    pub target_sync_matches: u64,
    pub update: UpdateConfig,
    pub reward_mode: RewardMode,
    pub best_of: BestOf,
    pub fatigue: bool,
    /// A checkpoint every this many matches (and at the end).
    pub checkpoint_every: u64,
    /// libtorch threads.
    pub threads: i32,
}

impl Default for TrainConfig {
    fn default() -> TrainConfig {
        TrainConfig {
            seed: 0,
            matches: 1500,
            max_steps: 750,
            curriculum: Curriculum::Paper,
            epsilon: EpsilonSchedule::default(),
            replay_capacity: 20_000,
            batch_size: 128,
            learning_starts: 128,
            replay_ratio: 1.0,
            target_sync_matches: 5,
            update: UpdateConfig::default(),
            reward_mode: RewardMode::Paper,
            best_of: BestOf::Three,
            fatigue: true,
            checkpoint_every: 100,
            threads: 1,
        }
    }
}

impl TrainConfig {
    pub fn match_config(&self, skill: f64) -> MatchConfig {
        MatchConfig {
            skill,
            best_of: self.best_of,
            reward_mode: self.reward_mode,
            fatigue: self.fatigue,
            max_steps: self.max_steps,
        }
    }

    pub fn validate(&self) -> Result<(), String> {
        if self.batch_size == 0 || self.replay_capacity < self.batch_size {
            return Err("the replay buffer must hold at least one batch".into());
        }
        if self.learning_starts < self.batch_size {
            return Err("learning_starts must be at least one batch".into());
        }
        if !(self.replay_ratio >= 0.0 && self.replay_ratio.is_finite()) {
            return Err(format!(
                "replay ratio {} must be finite and non-negative",
                self.replay_ratio
            ));
        }
        if self.target_sync_matches == 0 || self.checkpoint_every == 0 {
            return Err("target sync and checkpoint intervals must be at least one match".into());
        }
        self.match_config(self.curriculum.skill(0)).validate().map_err(|e| e.to_string())
    }
}
