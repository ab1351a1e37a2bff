//! tennis-solve: the optimum of the game as played. The simulator's exact tools (`tennis_sim::
//! oracle` and the others) solve the point model, where fatigue is taken as 0; this crate solves
//! the game with fatigue on, as the simulator plays it, over the score and both fatigues, and
//! values a point policy (the point optimum's) in it. `docs/results/game-optimum.md` says what is
//! exact, what is rounded and what the bracket measured.
//!
//! - `cache`: the per-user cache the solves are kept in;
//! - `lattice`: the fatigue rules in lattice units and the opponent's grid, with the rounding a
//!   bound asks for;
//! - `game`: the solve (`solve`: the best play; `evaluate`: a given play), one table per score,
//!   the bounds' premise checked on every table (`Solution::monotone_breach`);
//! - `player`: the game's optimum as a player of the simulator (`OptimumPolicy`);
//! - `price`: the price of fatigue the game's values imply (`fatigue_price`);
//! - `sample`: it and the point optimum played on the same match seeds (`paired`);
//! - `values`: the game's values at every point's start, kept from a solve (`GameValues`);
//! - `game_value`: any policy's match-win in the game as played, from sampled matches with those
//!   values as a control variate (`read_matches`).

pub mod cache;
pub mod game;
pub mod game_value;
pub mod lattice;
pub mod player;
pub mod price;
pub mod sample;
pub mod values;

pub use cache::cache_root;
pub use game::{
    action_values, decisions, evaluate, point_optimum, solve, Agent, Breach, GameSpec,
    PointDecisions, Probe, Solution, Table,
};
pub use game_value::{
    match_seed, paired_difference, read_matches, read_policy, GameValue, Mean, Reading,
};
pub use lattice::{FatigueRules, OpponentGrid, Rounding};
pub use player::{cache_path, OptimumPolicy, PLAYER_SPACING};
pub use price::{fatigue_price, FatiguePrice};
pub use sample::{paired, Paired, Played, Sampled};
pub use values::{values_path, GameValues, VALUES_SPACING};
