//! tennis-sim: the tennis match simulator (its rules: `docs/simulator.md`), the policies that play
//! from a match's state (uniformly random, a playing style) and per-match statistics. The exact
//! tools over these rules (the point optimum, policy values, the point game, the predictor, the
//! game as played) live in `tennis-solve`, above this crate.
//!
//! A match is an episode: `Match::new(config, seed)`, then `Match::step(action)` once per agent
//! shot until `Match::is_over()`. Nothing here depends on tch, zenoh or tokio.
//!
//! A guided tour, leaves first:
//! - `rules`: every number of the rules; `action`: the ten actions and three phases; `opponent`:
//!   the paper's scripted opponent or a playing style;
//! - `score`: points, games, sets, tiebreaks, the service rotation; `court`: positions and depth;
//! - `shot`: a shot's odds; `reward`: the paper's reward and the others; `config`: `MatchConfig`;
//! - `observation`: the 18 features by name, and the point state (the score cleared); `decisions`: the point model's states, counted;
//! - `situation`: a situation given from outside, checked to be reachable;
//! - `tennis_match`: `Match`, one episode; `stats`: per-match statistics; `seed`: random streams;
//! - `policy`: policies, the random one and a style's.

pub mod action;
pub mod config;
pub mod court;
pub mod decisions;
pub mod observation;
pub mod opponent;
pub mod policy;
pub mod reward;
pub mod rules;
pub mod score;
pub mod seed;
pub mod shot;
pub mod situation;
pub mod stats;
pub mod tennis_match;

pub use action::{greedy_action, Action, ActionMask, Phase, ACTION_COUNT, PHASE_COUNT};
pub use decisions::{DecisionKind, DecisionState, DecisionTally};
pub use observation::{
    decision_of, fatigue_shapes, point_fatigue_state, point_phase_state, point_state, Feature,
    Observation, FATIGUE_DIFFERENCE_KNOTS, OBSERVATION_SCALE, OBSERVATION_SIZE,
    POINT_STATE_FATIGUE_SHAPES, POINT_STATE_KEPT, POINT_STATE_PRESSURE, POINT_STATE_RALLY,
};
pub use opponent::Opponent;
pub use policy::{play_out, Policy, RandomPolicy, StylePolicy};
pub use reward::{step_reward, RewardMode, ShotResult};
pub use score::{BestOf, Player, Score};
pub use seed::{derive_seed, Stream};
pub use shot::{shot_odds, ShotContext, ShotOdds};
pub use situation::{game_points, Situation, SituationError};
pub use stats::{MatchStats, PointSplit, PointTally};
pub use tennis_match::{
    BallDepth, ConfigError, Court, Match, MatchConfig, OpponentPolicy, Position, StartFatigue,
    StepError, StepOutcome,
};
