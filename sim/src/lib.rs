//! tennis-sim: the tennis match simulator (its rules: `docs/simulator.md`), its baseline policies
//! (uniformly random and the exact win-maximising oracle) and per-match statistics.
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
//! - `policy`: policies and the random one; `oracle`: the exact optimum (point model, action
//!   values, regret, the scoring chain); `policy_value`: the exact match-win of any
//!   deterministic policy that reads observations, over `score_chain` (every score, as a Markov
//!   chain); `point_game`: the playing mode's point game solved exactly (best responses, the
//!   equilibrium, exploitability); `playing_value`: a policy's exact standing there at every
//!   score; `predictor`: the paper's strategy predictor
//!   (any policy's values beside the exact ones, for a situation a person writes).

pub mod action;
pub mod config;
pub mod court;
pub mod decisions;
pub mod observation;
pub mod opponent;
pub mod oracle;
pub mod playing_value;
pub mod point_game;
pub mod policy;
pub mod policy_value;
pub mod predictor;
pub mod reward;
pub mod rules;
pub mod sample_bound;
pub mod score;
pub mod score_chain;
pub mod seed;
pub mod shot;
pub mod situation;
pub mod stats;
pub mod tennis_match;

pub use action::{greedy_action, Action, ActionMask, Phase, ACTION_COUNT, PHASE_COUNT};
pub use decisions::{DecisionKind, DecisionState, DecisionTally};
pub use observation::{
    decision_of, point_phase_state, point_state, Feature, Observation, OBSERVATION_SCALE,
    OBSERVATION_SIZE, POINT_STATE_KEPT, POINT_STATE_PRESSURE, POINT_STATE_RALLY,
};
pub use opponent::Opponent;
pub use oracle::{
    OraclePolicy, PointModel, PointObjective, PointWinProbabilities, ScoringProbabilities,
};
pub use playing_value::PlayingTable;
pub use point_game::{PointGame, PointNode, Side};
pub use policy::{play_out, Policy, RandomPolicy, StylePolicy};
pub use policy_value::{ObservationPolicy, PolicyTable, PolicyValue, PolicyValueError};
pub use reward::{step_reward, RewardMode, ShotResult};
pub use score::{BestOf, Player, Score};
pub use seed::{derive_seed, Stream};
pub use shot::{shot_odds, ShotContext, ShotOdds};
pub use situation::{game_points, Situation, SituationError};
pub use stats::{MatchStats, PointSplit, PointTally};
pub use tennis_match::{
    BallDepth, ConfigError, Court, Match, MatchConfig, OpponentPolicy, Position, StepError,
    StepOutcome,
};
