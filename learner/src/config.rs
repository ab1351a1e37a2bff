//! Every setting that changes what a training run learns, in one struct, and the named presets
//! that fill it: `paper` (the paper's values, the default) and `strategy` (the recipe that learns
//! the optimum's strategy). Each field has its own command-line flag; the defaults live here only.

use crate::replay::Horizon;
use crate::schedule::{Curriculum, EpsilonSchedule, LearningRateDecay};
use serde::{Deserialize, Serialize};
use tennis_dqn::adam::AdamConfig;
use tennis_dqn::config::InvalidUpdateConfig;
use tennis_dqn::{Inputs, OutputInit, UpdateConfig};
use tennis_protocol::{PhaseShares, Sparring};
use tennis_sim::rules::TRAINING_MAX_STEPS;
use tennis_sim::{BestOf, ConfigError, MatchConfig, Opponent, RewardMode};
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
    /// Shots per transition (n-step returns, cut at the horizon; the paper: 1).
    pub n_step: usize,
    pub best_of: BestOf,
    pub fatigue: bool,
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

/// The named starting points of a configuration; flags then change single fields.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Preset {
    /// The paper's settings (the reproduction).
    Paper,
    /// The recipe that learns the point optimum's strategy (`docs/results/strategy.md`).
    Strategy,
    /// The point recipe with pacing's horizon: bootstrapping across point ends, each point's end
    /// discounted (`docs/results/pacing-protocol.md`).
    Pacing,
}

impl Preset {
    /// The update's threads unless `--threads` says: the paper's one, so that its log stays the
    /// reference; the others' two, both cores of the main job (`docs/results/strategy.md`, "The
    /// update on both cores").
    pub fn threads(self) -> i32 {
        match self {
            Preset::Paper => 1,
            Preset::Strategy | Preset::Pacing => 2,
        }
    }

    pub fn config(self) -> TrainConfig {
        let paper = TrainConfig {
            seed: 0,
            matches: 1500,
            max_steps: TRAINING_MAX_STEPS,
            curriculum: Curriculum::Paper,
            epsilon: EpsilonSchedule::default(),
            replay_capacity: 20_000,
            batch_size: 128,
            learning_starts: 128,
            updates_per_transition: 1.0,
            target_sync: TargetSync::EveryMatches(5),
            update: UpdateConfig::default(),
            reward_mode: RewardMode::Paper,
            horizon: Horizon::Match,
            point_discount: None,
            fatigue_price: None,
            n_step: 1,
            best_of: BestOf::Three,
            fatigue: true,
            lr_decay: None,
            opponent: Opponent::Paper,
            sparring: None,
            opponent_checkpoints: Vec::new(),
            average_over: None,
            average_share: None,
            init_seed: None,
            final_weights: FinalWeights::Playing,
            phase_shares: PhaseShares::default(),
        };
        match self {
            Preset::Paper => paper,
            // A low replay ratio over a large buffer: each transition sampled about 6 times
            // (0.0122 updates per transition x 512 per batch) instead of 64 (0.125 over 500,000).
            // The network is shown the point's state, not the score, which no value depends on
            // within the point; its hidden layers are 64 wide, not 128, which makes an update
            // about five times cheaper, and the actors send every return but only half the
            // serves and rally shots, so 54,000 matches give the return (the decision the data
            // resolve least) twice the data of 27,000 at the same updates; each bootstrapped
            // value is clamped to [-1, 1], the range every value lies in, and the output layers
            // start at zero, so that no action is preferred anywhere before the data say so; the
            // learning rate falls to a fifth over the run, and the network that plays is the
            // average of the online weights over the last 12,000 updates; the run ends with the
            // online weights, which the average lags (docs/results/strategy.md; `--output-init
            // uniform --matches 18000 --phase-shares all --updates-per-transition 0.02` is the
            // preset before, and that with `--final-weights playing` the one before it).
            Preset::Strategy => TrainConfig {
                matches: 54_000,
                curriculum: Curriculum::Fixed(0.9),
                epsilon: EpsilonSchedule { start: 0.5, decay: 1.0, floor: 0.5 },
                replay_capacity: 5_000_000,
                batch_size: 512,
                learning_starts: 10_000,
                updates_per_transition: 0.0122,
                target_sync: TargetSync::Polyak(0.005),
                update: UpdateConfig {
                    gamma: 1.0,
                    advantage_learning: 0.9,
                    inputs: Inputs::Point,
                    hidden_units: 64,
                    value_bound: Some(1.0),
                    output_init: OutputInit::Zero,
                    adam: AdamConfig { learning_rate: 2e-5, ..paper.update.adam },
                    ..paper.update
                },
                reward_mode: RewardMode::Points,
                horizon: Horizon::Point,
                lr_decay: Some(LearningRateDecay { last: 4e-6 }),
                average_over: Some(12_000),
                final_weights: FinalWeights::Online,
                // serve, return, rally
                phase_shares: PhaseShares([0.5, 1.0, 0.5]),
                ..paper
            },
            // The strategy recipe whose values reach past the point: the match is the horizon,
            // each point's end discounted by 0.95 (about twenty points ahead, about as long as
            // the fatigues take to reach their cap), each bootstrapped value clamped to the
            // range 1 / (1 - 0.95) that every discounted sum of points lies in, and a learning
            // rate five times the strategy preset's for values of that size.
            Preset::Pacing => {
                let strategy = Preset::Strategy.config();
                TrainConfig {
                    horizon: Horizon::Match,
                    point_discount: Some(0.95),
                    update: UpdateConfig {
                        value_bound: Some(20.0),
                        adam: AdamConfig { learning_rate: 1e-4, ..strategy.update.adam },
                        ..strategy.update
                    },
                    lr_decay: Some(LearningRateDecay { last: 2e-5 }),
                    ..strategy
                }
            }
        }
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

    /// Adam's learning rate during match `match_index`.
    pub fn learning_rate(&self, match_index: u64) -> f64 {
        let start = self.update.adam.learning_rate;
        self.lr_decay.map_or(start, |decay| decay.rate(start, match_index, self.matches))
    }

    pub fn validate(&self) -> Result<(), InvalidTrainConfig> {
        if !(1..=255).contains(&self.n_step) {
            return Err(format!("n-step returns of {} shots: 1 to 255", self.n_step).into());
        }
        if !self.phase_shares.is_all() && self.n_step != 1 {
            return Err(format!(
                "phase shares send some one-shot transitions of a match: n-step returns of {} \
                 shots need --phase-shares all",
                self.n_step
            )
            .into());
        }
        self.phase_shares.validate()?;
        if self.matches == 0 {
            return Err("a run trains at least one match".into());
        }
        if self.batch_size == 0 || self.replay_capacity < self.batch_size {
            return Err("the replay buffer must hold at least one batch".into());
        }
        if self.learning_starts < self.batch_size || self.learning_starts > self.replay_capacity {
            return Err(
                "learning_starts must be between one batch and the buffer's capacity".into()
            );
        }
        if !(self.updates_per_transition >= 0.0 && self.updates_per_transition.is_finite()) {
            return Err(format!(
                "updates per transition {} must be finite and non-negative",
                self.updates_per_transition
            )
            .into());
        }
        if let Some(decay) = self.lr_decay {
            if !(decay.last > 0.0 && decay.last.is_finite()) {
                return Err(
                    format!("the last learning rate {} must be positive", decay.last).into()
                );
            }
        }
        if let Some(sparring) = &self.sparring {
            sparring.validate()?;
        }
        if !self.opponent_checkpoints.is_empty()
            && self.sparring.as_ref().is_none_or(|s| s.league_share == 0.0)
        {
            return Err("opponent checkpoints are league members: give the league a share".into());
        }
        if let Some(sparring) = &self.sparring {
            if self.opponent_checkpoints.len() > sparring.league_size {
                return Err(format!(
                    "{} opponent checkpoints in a league of {}: raise --league-size",
                    self.opponent_checkpoints.len(),
                    sparring.league_size
                )
                .into());
            }
        }
        let e = &self.epsilon;
        if ![e.start, e.decay, e.floor].iter().all(|v| (0.0..=1.0).contains(v)) {
            return Err("epsilon start, decay and floor must lie in [0, 1]".into());
        }
        if self.average_over == Some(0) {
            return Err("an average over 0 updates: give at least 1, or none".into());
        }
        if let Some(share) = self.average_share {
            if self.average_over.is_none() || !(share > 0.0 && share <= 1.0) {
                return Err(format!(
                    "an average share of {share}: a number in (0, 1], with --average-over"
                )
                .into());
            }
        }
        if let Some(d) = self.point_discount {
            if !(0.0..1.0).contains(&d) || self.horizon != Horizon::Match || self.n_step != 1 {
                return Err(format!(
                    "a point discount of {d}: a number in [0, 1), with --horizon match and \
                     --n-step 1"
                )
                .into());
            }
        }
        if let Some(price) = self.fatigue_price {
            if !price.is_finite() {
                return Err(format!("a fatigue price of {price}: a finite number").into());
            }
        }
        // With a point discount the score reaches a value only through the match's end, which
        // the discount makes small: the point's state is then allowed too.
        if matches!(self.update.inputs, Inputs::Point | Inputs::PointPhase)
            && (self.reward_mode != RewardMode::Points
                || (self.horizon != Horizon::Point && self.point_discount.is_none()))
        {
            return Err("point inputs clear the score, which values depend on unless the \
                        reward is points and the horizon the point (--reward points --horizon \
                        point) or discounted at each point's end (--point-discount)"
                .into());
        }
        self.update.validate()?;
        Ok(self.match_config(self.curriculum.skill(0)).validate()?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_are_valid_and_the_paper_is_the_default() {
        for preset in [Preset::Paper, Preset::Strategy, Preset::Pacing] {
            preset.config().validate().unwrap();
        }
        assert_eq!(TrainConfig::default(), Preset::Paper.config());
        assert_eq!(TrainConfig::default().target_sync, TargetSync::EveryMatches(5));
    }

    #[test]
    fn a_point_discount_goes_with_the_match_as_the_horizon_and_one_shot_transitions() {
        let pacing = Preset::Pacing.config();
        let refused = |config: TrainConfig| config.validate().unwrap_err().to_string();
        for d in [1.0, -0.1, f64::NAN] {
            assert!(refused(TrainConfig { point_discount: Some(d), ..pacing.clone() })
                .contains("a number in [0, 1)"));
        }
        let point = TrainConfig { horizon: Horizon::Point, ..pacing.clone() };
        assert!(refused(point).contains("--horizon match"));
        let n_step =
            TrainConfig { n_step: 3, phase_shares: PhaseShares::default(), ..pacing.clone() };
        assert!(refused(n_step).contains("--n-step 1"));
        // Without it, the point's state (the score cleared) needs the point as the horizon.
        let undiscounted = TrainConfig { point_discount: None, ..pacing };
        assert!(refused(undiscounted).contains("point inputs clear the score"));
    }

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
