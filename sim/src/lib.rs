//! tennis-sim: the tennis match simulator (its rules: `docs/simulator.md`), its baseline policies
//! (uniformly random and the exact win-maximising oracle) and per-match statistics.
//!
//! A match is an episode: `Match::new(config, seed)`, then `Match::step(action)` once per agent
//! shot until `Match::is_over()`. Nothing here depends on tch, zenoh or tokio.

pub mod action;
pub mod config;
pub mod court;
pub mod decisions;
pub mod observation;
pub mod oracle;
pub mod policy;
pub mod reward;
pub mod rules;
pub mod score;
pub mod seed;
pub mod shot;
pub mod situation;
pub mod stats;
pub mod tennis_match;

pub use action::{Action, Phase, ACTION_COUNT, PHASE_COUNT};
pub use decisions::{DecisionKind, DecisionState, DecisionTally};
pub use observation::{decision_of, Feature, Observation, OBSERVATION_SCALE, OBSERVATION_SIZE};
pub use oracle::{
    OraclePolicy, PointModel, PointObjective, PointWinProbabilities, ScoringProbabilities,
};
pub use policy::{play_out, Policy, RandomPolicy};
pub use reward::{step_reward, RewardMode, ShotResult};
pub use score::{BestOf, Player, Score};
pub use seed::{derive_seed, Stream};
pub use shot::{shot_odds, ShotContext, ShotOdds};
pub use situation::{game_points, Situation, SituationError};
pub use stats::{MatchStats, PointSplit, PointTally};
pub use tennis_match::{
    BallDepth, ConfigError, Match, MatchConfig, Position, StepError, StepOutcome,
};
