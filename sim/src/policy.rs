//! Policies that play a match from its state: the uniformly random baseline, and a playing
//! style's table played from the agent's seat.

use crate::action::Action;
use crate::opponent::Opponent;
use crate::rules::styles::StyleTable;
use crate::tennis_match::{Match, Position, StepError};
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

/// Chooses the next shot; must return one of `state.valid_actions()`.
pub trait Policy {
    fn select_action(&mut self, state: &Match) -> Action;
}

/// Uniform over the valid actions of the current phase, with its own seeded generator (so the
/// match's generator only ever draws shot outcomes).
#[derive(Clone, Debug)]
pub struct RandomPolicy {
    rng: Xoshiro256PlusPlus,
}

impl RandomPolicy {
    pub fn new(seed: u64) -> RandomPolicy {
        RandomPolicy { rng: Xoshiro256PlusPlus::seed_from_u64(seed) }
    }
}

impl Policy for RandomPolicy {
    #[inline]
    fn select_action(&mut self, state: &Match) -> Action {
        let valid = state.valid_actions();
        valid[self.rng.random_range(0..valid.len())]
    }
}

/// A style's table (`rules::styles`) played from the agent's seat, with its own seeded generator:
/// the same player the opponent of that style is, seated on the other side.
#[derive(Clone, Debug)]
pub struct StylePolicy {
    table: &'static StyleTable,
    rng: Xoshiro256PlusPlus,
}

impl StylePolicy {
    /// `None` for the paper's opponent, which has no shots of its own.
    pub fn new(style: Opponent, seed: u64) -> Option<StylePolicy> {
        Some(StylePolicy { table: style.table()?, rng: Xoshiro256PlusPlus::seed_from_u64(seed) })
    }
}

impl Policy for StylePolicy {
    fn select_action(&mut self, state: &Match) -> Action {
        let u: f64 = self.rng.random();
        self.table.pick(
            state.phase(),
            state.agent_position() == Position::Net,
            state.opponent_position() == Position::Net,
            u,
        )
    }
}

/// Plays `policy` in `state` until the match is over; fails if the policy breaks its contract.
pub fn play_out(state: &mut Match, policy: &mut impl Policy) -> Result<(), StepError> {
    while !state.is_over() {
        let action = policy.select_action(state);
        state.step(action)?;
    }
    Ok(())
}
