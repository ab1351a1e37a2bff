//! Policies that play a match from its state, and the uniformly random baseline.

use crate::action::Action;
use crate::tennis_match::{Match, StepError};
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

/// Plays `policy` in `state` until the match is over; fails if the policy breaks its contract.
pub fn play_out(state: &mut Match, policy: &mut impl Policy) -> Result<(), StepError> {
    while !state.is_over() {
        let action = policy.select_action(state);
        state.step(action)?;
    }
    Ok(())
}
