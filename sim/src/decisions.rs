//! Every decision of a match counted by the state the point model distinguishes (pressure, rally
//! length up to the stationary tail, agent at the net) and the action taken, so that a sweep can
//! price each decision against the optimum's action values afterwards (the exact regret).

use crate::action::{Action, Phase};
use crate::rules::VERY_LONG_RALLY;

/// Rally lengths 0..=15 have their own odds; from 16 on they no longer change.
pub const STATIONARY_RALLY: u16 = VERY_LONG_RALLY + 1;
/// Rally lengths of the rally phase: 1..=STATIONARY_RALLY.
const RALLY_LENGTHS: usize = STATIONARY_RALLY as usize;

/// A decision's state as the fatigue-free point model sees it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct DecisionState {
    pub pressure: bool,
    /// Capped at `STATIONARY_RALLY`.
    pub rally_length: u16,
    pub agent_at_net: bool,
}

impl DecisionState {
    pub fn new(pressure: bool, rally_length: u16, agent_at_net: bool) -> DecisionState {
        DecisionState { pressure, rally_length: rally_length.min(STATIONARY_RALLY), agent_at_net }
    }
}

/// The tally's places, only for decisions that can occur: the serve's and the return's actions by
/// pressure (both are played at rally length 0 from the baseline), then the rally's by pressure,
/// rally length, position. 268 places (a match's tally is about 1 kB, so that a thousand matches
/// stepped side by side stay in a core's cache).
const SERVE_PLACES: usize = 2 * 3;
const RETURN_PLACES: usize = 2 * 3;
const RALLY_PLACES: usize = 2 * RALLY_LENGTHS * 2 * 4;
const PLACES: usize = SERVE_PLACES + RETURN_PLACES + RALLY_PLACES;

/// Where a decision is counted: its action's place in its phase, after the places of the states
/// before it.
fn place(state: DecisionState, action: Action) -> usize {
    let phase = action.phase();
    let within = action.id() - phase.actions()[0].id();
    let width = phase.actions().len();
    let pressure = usize::from(state.pressure);
    match phase {
        Phase::Serve => pressure * width + within,
        Phase::Return => SERVE_PLACES + pressure * width + within,
        Phase::Rally => {
            debug_assert!(state.rally_length >= 1, "a rally shot at rally length 0");
            let rally = usize::from(state.rally_length) - 1;
            let row = (pressure * RALLY_LENGTHS + rally) * 2 + usize::from(state.agent_at_net);
            SERVE_PLACES + RETURN_PLACES + row * width + within
        }
    }
}

/// The decision a place counts (the inverse of `place`).
fn decision_at(place: usize) -> (DecisionState, Action) {
    let at = |phase: Phase, index: usize| phase.actions()[index % phase.actions().len()];
    if place < SERVE_PLACES {
        (DecisionState::new(place >= 3, 0, false), at(Phase::Serve, place))
    } else if place < SERVE_PLACES + RETURN_PLACES {
        let place = place - SERVE_PLACES;
        (DecisionState::new(place >= 3, 0, false), at(Phase::Return, place))
    } else {
        let place = place - SERVE_PLACES - RETURN_PLACES;
        let row = place / 4;
        let state = DecisionState::new(
            row / (2 * RALLY_LENGTHS) == 1,
            ((row / 2) % RALLY_LENGTHS) as u16 + 1,
            row % 2 == 1,
        );
        (state, at(Phase::Rally, place))
    }
}

/// The four kinds of decision the regret is reported by.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum DecisionKind {
    Serve,
    Return,
    RallyBaseline,
    RallyNet,
}

impl DecisionKind {
    pub const ALL: [DecisionKind; 4] = [
        DecisionKind::Serve,
        DecisionKind::Return,
        DecisionKind::RallyBaseline,
        DecisionKind::RallyNet,
    ];

    pub fn of(phase: Phase, agent_at_net: bool) -> DecisionKind {
        match (phase, agent_at_net) {
            (Phase::Serve, _) => DecisionKind::Serve,
            (Phase::Return, _) => DecisionKind::Return,
            (Phase::Rally, false) => DecisionKind::RallyBaseline,
            (Phase::Rally, true) => DecisionKind::RallyNet,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            DecisionKind::Serve => "serve",
            DecisionKind::Return => "return",
            DecisionKind::RallyBaseline => "rally_baseline",
            DecisionKind::RallyNet => "rally_net",
        }
    }
}

/// Decisions counted by (state, action), held inline (no allocation of its own: a match and its
/// tally sit together in memory).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct DecisionTally {
    counts: [u32; PLACES],
}

impl Default for DecisionTally {
    fn default() -> DecisionTally {
        DecisionTally { counts: [0; PLACES] }
    }
}

impl DecisionTally {
    #[inline]
    pub fn record(&mut self, state: DecisionState, action: Action) {
        self.counts[place(state, action)] += 1;
    }

    /// Adds another tally (a sweep's total over its matches).
    pub fn add(&mut self, other: &DecisionTally) {
        for (total, count) in self.counts.iter_mut().zip(&other.counts) {
            *total = total.checked_add(*count).expect("over 4 billion decisions of one kind");
        }
    }

    pub fn total(&self) -> u64 {
        self.counts.iter().map(|&c| u64::from(c)).sum()
    }

    /// Every (state, action, count) with a count above zero, in the order of the state (pressure,
    /// rally length, position) and the action's id.
    pub fn iter(&self) -> impl Iterator<Item = (DecisionState, Action, u64)> {
        let mut seen: Vec<_> = self
            .counts
            .iter()
            .enumerate()
            .filter(|(_, &c)| c > 0)
            .map(|(i, &count)| {
                let (state, action) = decision_at(i);
                (state, action, u64::from(count))
            })
            .collect();
        seen.sort_by_key(|&(state, action, _)| (state, action.id()));
        seen.into_iter()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn states_round_trip_and_counts_add_up() {
        let mut tally = DecisionTally::default();
        let state = DecisionState::new(true, 40, true);
        assert_eq!(state.rally_length, STATIONARY_RALLY);
        tally.record(state, Action::RallyNeutral);
        tally.record(state, Action::RallyNeutral);
        tally.record(DecisionState::new(false, 0, false), Action::ServeFlatT);
        let mut other = tally.clone();
        other.add(&tally);
        let seen: Vec<_> = other.iter().collect();
        assert_eq!(
            seen,
            vec![
                (DecisionState::new(false, 0, false), Action::ServeFlatT, 2),
                (state, Action::RallyNeutral, 4),
            ]
        );
        assert_eq!(other.total(), 6);
        for index in 0..PLACES {
            let (state, action) = decision_at(index);
            assert_eq!(place(state, action), index);
        }
    }
}
