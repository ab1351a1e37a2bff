//! The named presets: the paper's settings (the reproduction, the default), the point recipe
//! (`strategy`) and the pacing recipe; flags then change single fields of the one a run names.

use super::{FinalWeights, TargetSync, TrainConfig};
use crate::replay::Horizon;
use crate::schedule::{Curriculum, EpsilonSchedule, LearningRateDecay};
use tennis_dqn::adam::AdamConfig;
use tennis_dqn::{Inputs, OutputInit, UpdateConfig};
use tennis_protocol::PhaseShares;
use tennis_sim::rules::TRAINING_MAX_STEPS;
use tennis_sim::{BestOf, Opponent, RewardMode, StartFatigue};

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
    /// reference; the others' two, both cores of the main job (`docs/results/journal/strategy.md`, "The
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
            fatigue_price_from: None,
            n_step: 1,
            best_of: BestOf::Three,
            fatigue: true,
            start_fatigue: StartFatigue::Fresh,
            lr_decay: None,
            opponent: Opponent::Paper,
            sparring: None,
            opponent_checkpoints: Vec::new(),
            average_over: None,
            average_share: None,
            init_seed: None,
            final_weights: FinalWeights::Playing,
            phase_shares: PhaseShares::default(),
            tabular_bins: None,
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
}
