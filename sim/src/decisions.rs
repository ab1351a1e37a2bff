//! Every decision of a match counted by the state the point model distinguishes (pressure, rally
//! length up to the stationary tail, agent at the net) and the action taken, so that a sweep can
//! price each decision against the optimum's action values afterwards (the exact regret).

use crate::action::{Action, Phase, ACTION_COUNT};
use crate::rules::VERY_LONG_RALLY;

/// Rally lengths 0..=15 have their own odds; from 16 on they no longer change.
pub const STATIONARY_RALLY: u16 = VERY_LONG_RALLY + 1;
const RALLY_STATES: usize = STATIONARY_RALLY as usize + 1;
const STATES: usize = 2 * RALLY_STATES * 2;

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

    fn index(self) -> usize {
        (usize::from(self.pressure) * RALLY_STATES + usize::from(self.rally_length)) * 2
            + usize::from(self.agent_at_net)
    }

    fn from_index(index: usize) -> DecisionState {
        DecisionState {
            pressure: index / (2 * RALLY_STATES) == 1,
            rally_length: ((index / 2) % RALLY_STATES) as u16,
            agent_at_net: index % 2 == 1,
        }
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

/// Decisions counted by (state, action).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct DecisionTally {
    counts: Vec<u64>,
}

impl Default for DecisionTally {
    fn default() -> DecisionTally {
        DecisionTally { counts: vec![0; STATES * ACTION_COUNT] }
    }
}

impl DecisionTally {
    #[inline]
    pub fn record(&mut self, state: DecisionState, action: Action) {
        self.counts[state.index() * ACTION_COUNT + action.id()] += 1;
    }

    pub fn add(&mut self, other: &DecisionTally) {
        for (total, count) in self.counts.iter_mut().zip(&other.counts) {
            *total += count;
        }
    }

    pub fn total(&self) -> u64 {
        self.counts.iter().sum()
    }

    /// Every (state, action, count) with a count above zero.
    pub fn iter(&self) -> impl Iterator<Item = (DecisionState, Action, u64)> + '_ {
        self.counts.iter().enumerate().filter(|(_, &c)| c > 0).map(|(i, &count)| {
            let action = Action::ALL[i % ACTION_COUNT];
            (DecisionState::from_index(i / ACTION_COUNT), action, count)
        })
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
        for index in 0..STATES {
            assert_eq!(DecisionState::from_index(index).index(), index);
        }
    }
}
