//! tennis-solve: the optimum of the game as played. The simulator's exact tools (`tennis_sim::
//! oracle` and the others) solve the point model, where fatigue is taken as 0; this crate solves
//! the game with fatigue on, as the simulator plays it, over the score and both fatigues.
//!
//! - `lattice`: the fatigue rules in lattice units and the opponent's grid, with the rounding a
//!   bound asks for;
//! - `game`: the solve itself (`solve`), one table per score, and the bracket's premise checked
//!   (`Solution::monotone_breach`).

pub mod game;
pub mod lattice;

pub use game::{evaluate, point_optimum, solve, Agent, GameSpec, Solution, Table};
pub use lattice::{FatigueRules, OpponentGrid, Rounding};
