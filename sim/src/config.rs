//! What a match is played under: the opponent (the paper's or a playing style) and its skill, the
//! format, the reward, fatigue and the step limit.

use crate::opponent::Opponent;
use crate::reward::RewardMode;
use crate::rules::{EVALUATION_SAFETY_CAP_STEPS, TRAINING_MAX_STEPS};
use crate::score::BestOf;
use rand::Rng;
use serde::{Deserialize, Serialize};
use thiserror::Error;

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct MatchConfig {
    /// Opponent skill in [0, 1].
    pub skill: f64,
    pub best_of: BestOf,
    pub reward_mode: RewardMode,
    /// Fatigue dynamics on (the paper's model) or off (both fatigues stay 0; exactly solvable).
    pub fatigue: bool,
    /// The match is truncated after this many agent shots.
    pub max_steps: u32,
    /// The paper's scripted opponent (the default) or a playing style.
    #[serde(default)]
    pub opponent: Opponent,
}

impl MatchConfig {
    /// A training episode: truncated after 750 steps.
    pub fn training(skill: f64) -> MatchConfig {
        MatchConfig {
            skill,
            best_of: BestOf::Three,
            reward_mode: RewardMode::Paper,
            fatigue: true,
            max_steps: TRAINING_MAX_STEPS,
            opponent: Opponent::Paper,
        }
    }

    /// An evaluation match: played to the end, with only a safety cap.
    pub fn evaluation(skill: f64) -> MatchConfig {
        MatchConfig { max_steps: EVALUATION_SAFETY_CAP_STEPS, ..MatchConfig::training(skill) }
    }

    pub fn validate(&self) -> Result<(), ConfigError> {
        if !(0.0..=1.0).contains(&self.skill) {
            return Err(ConfigError::SkillOutOfRange(self.skill));
        }
        if self.max_steps == 0 {
            return Err(ConfigError::ZeroStepLimit);
        }
        Ok(())
    }
}

/// Where a training match's fatigues start: fresh, as every match of the game does, or drawn
/// uniformly over the plane of both fatigues, each on thousandths (exploring starts: every pair
/// of fatigues gets data, not only the one climb from fresh to the cap a match passes through).
/// The game is the same from there on; only where its data come from changes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum StartFatigue {
    #[default]
    Fresh,
    Uniform,
}

impl StartFatigue {
    pub fn is_fresh(&self) -> bool {
        *self == StartFatigue::Fresh
    }

    /// The agent's and the opponent's fatigue at the first shot, drawn from `rng` where uniform
    /// (nothing is drawn where fresh).
    pub fn draw(self, rng: &mut impl Rng) -> [f64; 2] {
        match self {
            StartFatigue::Fresh => [0.0; 2],
            StartFatigue::Uniform => {
                [0; 2].map(|_| f64::from(rng.random_range(0..=1000u16)) / 1000.0)
            }
        }
    }
}

impl std::str::FromStr for StartFatigue {
    type Err = String;

    fn from_str(text: &str) -> Result<StartFatigue, String> {
        match text {
            "fresh" => Ok(StartFatigue::Fresh),
            "uniform" => Ok(StartFatigue::Uniform),
            other => Err(format!("start fatigue {other:?}: fresh or uniform")),
        }
    }
}

impl std::fmt::Display for StartFatigue {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            StartFatigue::Fresh => "fresh",
            StartFatigue::Uniform => "uniform",
        })
    }
}

#[derive(Debug, Error, PartialEq)]
pub enum ConfigError {
    #[error("opponent skill {0} is outside [0, 1]")]
    SkillOutOfRange(f64),
    #[error("the step limit must be at least 1")]
    ZeroStepLimit,
}
