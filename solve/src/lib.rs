//! tennis-solve: the exact tools over the simulator's rules (`tennis-sim`, below this crate): the
//! point model and the scoring chain, where fatigue is taken as 0; the optimum of the game as
//! played, with fatigue on, over the score and both fatigues; and what is measured against them.
//! `docs/results/game-optimum.md` says what is exact, what is rounded and what the bracket
//! measured.
//!
//! A guided tour, the fatigue-free tools first:
//! - `oracle`: the point optimum (the point model, action values, regret, the scoring
//!   probabilities) and its policy (`OraclePolicy`); `score_chain`: every score as a Markov chain;
//! - `policy_value`: the exact match-win of any deterministic policy that reads observations;
//! - `point_game`: the playing mode's point game solved exactly (best responses, the
//!   equilibrium, exploitability); `playing_value`: a policy's exact standing there at every
//!   score;
//! - `sample_bound`: the data bound (an ideal per-state learner on a run's data);
//! - `predictor`: the paper's strategy predictor (any policy's values beside the exact ones, for
//!   a situation a person writes);
//!
//! then the game as played:
//! - `cache`: the per-user cache the solves are kept in;
//! - `lattice`: the fatigue rules in lattice units and the opponent's grid, with the rounding a
//!   bound asks for;
//! - `game`: the solve (`solve`: the best play; `evaluate`: a given play), one table per score,
//!   the bounds' premise checked on every table (`Solution::monotone_breach`);
//! - `player`: the game's optimum as a player of the simulator (`OptimumPolicy`);
//! - `price`: the price of fatigue the game's values imply (`fatigue_price`);
//! - `priced`: the learner's priced objective (`--fatigue-price`, the point as the horizon)
//!   solved exactly (`priced_policy`), to be valued in the game as played (`Agent::Decided`);
//! - `sample`: it and the point optimum played on the same match seeds (`paired`);
//! - `values`: the game's values at every point's start, kept from a solve (`GameValues`);
//! - `game_value`: any policy's match-win in the game as played, from sampled matches with those
//!   values as a control variate (`read_matches`), and its decisions priced by the game's action
//!   values (`GameRegret`: the shortfall from the game's optimum by phase).

pub mod cache;
pub mod game;
pub mod game_value;
pub mod lattice;
pub mod oracle;
pub mod player;
pub mod playing_value;
pub mod point_game;
pub mod policy_value;
pub mod predictor;
pub mod price;
pub mod priced;
pub mod sample;
pub mod sample_bound;
pub mod score_chain;
pub mod values;

pub use cache::cache_root;
pub use game::{
    action_values, decisions, evaluate, point_optimum, solve, Agent, Breach, FatiguePolicy,
    GameSpec, PointDecisions, Probe, Solution, Table,
};
pub use game_value::{
    match_seed, paired_difference, read_matches, read_policy, GameRegret, GameValue, Mean, Priced,
    Reading,
};
pub use lattice::{FatigueRules, OpponentGrid, Rounding};
pub use oracle::{
    OraclePolicy, PointModel, PointObjective, PointWinProbabilities, ScoringProbabilities,
};
pub use player::{cache_path, OptimumPolicy, PLAYER_SPACING};
pub use playing_value::PlayingTable;
pub use point_game::{PointGame, PointNode, Side};
pub use policy_value::{ObservationPolicy, PolicyTable, PolicyValue, PolicyValueError};
pub use price::{fatigue_price, FatiguePrice};
pub use sample::{paired, Paired, Played, Sampled};
pub use values::{values_path, GameValues, VALUES_SPACING};
