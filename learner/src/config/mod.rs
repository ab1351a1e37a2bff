//! Every setting that changes what a training run learns, in one struct (each field has its own
//! command-line flag), the named presets that fill it (`preset`: the only place defaults live)
//! and what makes it valid (`checks`).

mod checks;
mod preset;

pub use preset::Preset;

use crate::replay::Horizon;
use crate::schedule::{Curriculum, EpsilonSchedule, LearningRateDecay};
use serde::{Deserialize, Serialize};
use tennis_dqn::config::InvalidUpdateConfig;
use tennis_dqn::UpdateConfig;
use tennis_protocol::{PhaseShares, Sparring};
use tennis_sim::{BestOf, ConfigError, MatchConfig, Opponent, RewardMode, StartFatigue};
use thiserror::Error;

/// A training setting outside its range, or settings that do not go together.
#[derive(Debug, Error, PartialEq)]
pub enum InvalidTrainConfig {
    #[error("{0}")]
    Setting(String),
    #[error(transparent)]
    Update(#[from] InvalidUpdateConfig),
    #[error(transparent)]
    Match(#[from] ConfigError),
}

impl From<String> for InvalidTrainConfig {
    fn from(message: String) -> InvalidTrainConfig {
        InvalidTrainConfig::Setting(message)
    }
}

impl From<&str> for InvalidTrainConfig {
    fn from(message: &str) -> InvalidTrainConfig {
        InvalidTrainConfig::Setting(message.to_string())
    }
}

/// How the target network follows the online one.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TargetSync {
    /// A hard copy every this many finished matches (the paper: 5).
    EveryMatches(u64),
    /// A hard copy every this many gradient steps.
    EveryUpdates(u64),
    /// After every gradient step, target += tau (online - target) (Polyak averaging).
    Polyak(f64),
}

impl std::str::FromStr for TargetSync {
    type Err = String;
    fn from_str(s: &str) -> Result<TargetSync, String> {
        let bad =
            || format!("unknown target sync {s:?} (matches:<n>, updates:<n> or polyak:<tau>)");
        let (kind, value) = s.split_once(':').ok_or_else(bad)?;
        match kind {
            "matches" => match value.parse::<u64>() {
                Ok(n) if n > 0 => Ok(TargetSync::EveryMatches(n)),
                _ => Err(format!("target sync every {value:?} matches: a whole number >= 1")),
            },
            "updates" => match value.parse::<u64>() {
                Ok(n) if n > 0 => Ok(TargetSync::EveryUpdates(n)),
                _ => Err(format!("target sync every {value:?} updates: a whole number >= 1")),
            },
            "polyak" => match value.parse::<f64>() {
                Ok(tau) if tau > 0.0 && tau <= 1.0 => Ok(TargetSync::Polyak(tau)),
                _ => Err(format!("Polyak tau {value:?} must be in (0, 1]")),
            },
            _ => Err(bad()),
        }
    }
}

impl std::fmt::Display for TargetSync {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            TargetSync::EveryMatches(n) => write!(f, "matches:{n}"),
            TargetSync::EveryUpdates(n) => write!(f, "updates:{n}"),
            TargetSync::Polyak(tau) => write!(f, "polyak:{tau}"),
        }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrainConfig {
    pub seed: u64,
    /// The seed the network's first weights are drawn from (none: `seed`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub init_seed: Option<u64>,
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
    /// Gradient steps owed per transition taken in (the paper: one). The learner pays what it
    /// owes; in `run` mode, 0 lets actors and learner run free.
    pub updates_per_transition: f64,
    pub target_sync: TargetSync,
    pub update: UpdateConfig,
    pub reward_mode: RewardMode,
    /// Where bootstrapping stops: the end of the match, or the end of every point.
    pub horizon: Horizon,
    /// With the match as the horizon, the discount at each point's end (none: 1): pacing's
    /// horizon, about 1 / (1 - d) points, without discounting the shots of a point.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub point_discount: Option<f64>,
    /// The price of fatigue in the reward's units (none: 0): a unit of a player's fatigue `f` is
    /// worth `1 - f^2` of it, to the agent where it is the opponent's and against it where it is
    /// its own; a potential where values bootstrap, the point's last reward where the point ends
    /// the horizon (`ReplayBuffer::fatigue_priced`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fatigue_price: Option<f64>,
    /// The price at the run's first match, falling linearly to `fatigue_price` at its last
    /// (none: `fatigue_price` throughout): a high price first makes the rest of the rally cheap,
    /// the play under which the objective's margins are wide (`docs/results/pacing-protocol.md`,
    /// "What pricing can reach, exactly").
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fatigue_price_from: Option<f64>,
    /// Shots per transition (n-step returns, cut at the horizon; the paper: 1).
    pub n_step: usize,
    pub best_of: BestOf,
    pub fatigue: bool,
    /// Where training matches' fatigues start: fresh (the game's start) or drawn over the plane
    /// (exploring starts; evaluation always starts fresh).
    #[serde(default, skip_serializing_if = "StartFatigue::is_fresh")]
    pub start_fatigue: StartFatigue,
    /// Adam's rate falls from `update.adam`'s to this over the run (none: constant).
    #[serde(default)]
    pub lr_decay: Option<LearningRateDecay>,
    /// The paper's scripted opponent (the default) or a playing style.
    #[serde(default)]
    pub opponent: Opponent,
    /// Whom the matches are played against beyond the match rules' opponent: a mix of styles,
    /// a league of the run's own past snapshots (self-play), or both (none: the rules' only).
    #[serde(default)]
    pub sparring: Option<Sparring>,
    /// Checkpoints whose online networks are the league's first members (opponents to train
    /// against; with no self-play the league stays these).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub opponent_checkpoints: Vec<std::path::PathBuf>,
    /// The network that plays (the actors', the evaluator's, the checkpoints' playing network): an
    /// exponential average of the online weights over about this many updates (a running mean
    /// until then), or the online network itself (none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub average_over: Option<u64>,
    /// The average's span grows to this share of the updates so far once that is the longer
    /// (none: it stays `average_over`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub average_share: Option<f64>,
    /// The weights the run ends with, in its last checkpoint's playing network and its final snapshot:
    /// the network that plays (the default) or the online network.
    #[serde(default, skip_serializing_if = "FinalWeights::is_playing")]
    pub final_weights: FinalWeights,
    /// The share of each phase's decisions actors send (`tennis_protocol::PhaseShares`; all: the
    /// paper's).
    #[serde(default, skip_serializing_if = "PhaseShares::is_all")]
    pub phase_shares: PhaseShares,
    /// A tabular learner trained beside the network on the same batches, each fatigue in this many
    /// bins (`tennis_dqn::tabular`; none: no table), saved in the last checkpoint.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tabular_bins: Option<u16>,
}

/// The weights a run ends with. A playing average lags the online weights (by about `average_over`
/// updates); where the run is still learning at its end, the online weights are the newer ones.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum FinalWeights {
    /// The network that plays: the average of the online weights where there is one.
    #[default]
    Playing,
    /// The online network, once the last match is played, unless its greedy choices on the
    /// newest states the run reached differ from the average's at more than 2% of them (the
    /// last updates tipped it): then the average, and the log says so.
    Online,
}

impl FinalWeights {
    fn is_playing(&self) -> bool {
        *self == FinalWeights::Playing
    }
}

impl Default for TrainConfig {
    fn default() -> TrainConfig {
        Preset::Paper.config()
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
            opponent: self.opponent,
        }
    }

    /// The price of fatigue during match `match_index` (0 where none).
    pub fn fatigue_price_at(&self, match_index: u64) -> f64 {
        let last = self.fatigue_price.unwrap_or(0.0);
        self.fatigue_price_from.map_or(last, |first| {
            let progress = (match_index as f64 / (self.matches.max(2) - 1) as f64).min(1.0);
            first + (last - first) * progress
        })
    }

    /// Adam's learning rate during match `match_index`.
    pub fn learning_rate(&self, match_index: u64) -> f64 {
        let start = self.update.adam.learning_rate;
        self.lr_decay.map_or(start, |decay| decay.rate(start, match_index, self.matches))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn target_sync_parses_and_refuses() {
        assert_eq!("matches:5".parse::<TargetSync>(), Ok(TargetSync::EveryMatches(5)));
        assert_eq!("polyak:0.01".parse::<TargetSync>(), Ok(TargetSync::Polyak(0.01)));
        assert_eq!("updates:2000".parse::<TargetSync>(), Ok(TargetSync::EveryUpdates(2000)));
        for bad in ["matches:0", "updates:0", "polyak:0", "polyak:2", "hard", "matches:x"] {
            assert!(bad.parse::<TargetSync>().is_err(), "{bad}");
        }
        let sync = TargetSync::Polyak(0.005);
        assert_eq!(sync.to_string().parse::<TargetSync>(), Ok(sync));
    }
}
