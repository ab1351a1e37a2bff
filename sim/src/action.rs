//! The ten tactical actions and the three phases that decide which of them are valid.

use serde::{Deserialize, Serialize};
use std::fmt;

pub const ACTION_COUNT: usize = 10;
pub const PHASE_COUNT: usize = 3;

/// One shot the agent can play; the discriminant is the action id of the paper.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[repr(u8)]
pub enum Action {
    ServeFlatWide = 0,
    ServeFlatT = 1,
    ServeKickBody = 2,
    ReturnAggressive = 3,
    ReturnNeutral = 4,
    ReturnBlock = 5,
    RallyAggressive = 6,
    RallyNeutral = 7,
    ApproachNet = 8,
    DefensiveLob = 9,
}

impl Action {
    pub const ALL: [Action; ACTION_COUNT] = [
        Action::ServeFlatWide,
        Action::ServeFlatT,
        Action::ServeKickBody,
        Action::ReturnAggressive,
        Action::ReturnNeutral,
        Action::ReturnBlock,
        Action::RallyAggressive,
        Action::RallyNeutral,
        Action::ApproachNet,
        Action::DefensiveLob,
    ];

    pub const fn id(self) -> usize {
        self as usize
    }

    pub fn from_id(id: usize) -> Option<Action> {
        Action::ALL.get(id).copied()
    }

    pub const fn phase(self) -> Phase {
        match self {
            Action::ServeFlatWide | Action::ServeFlatT | Action::ServeKickBody => Phase::Serve,
            Action::ReturnAggressive | Action::ReturnNeutral | Action::ReturnBlock => Phase::Return,
            _ => Phase::Rally,
        }
    }

    pub const fn name(self) -> &'static str {
        match self {
            Action::ServeFlatWide => "serve_flat_wide",
            Action::ServeFlatT => "serve_flat_t",
            Action::ServeKickBody => "serve_kick_body",
            Action::ReturnAggressive => "return_aggressive",
            Action::ReturnNeutral => "return_neutral",
            Action::ReturnBlock => "return_block",
            Action::RallyAggressive => "rally_aggressive",
            Action::RallyNeutral => "rally_neutral",
            Action::ApproachNet => "approach_net",
            Action::DefensiveLob => "defensive_lob",
        }
    }
}

impl fmt::Display for Action {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Which group of actions is valid: serve and return at the start of a point, rally after.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Phase {
    Serve,
    Return,
    Rally,
}

impl Phase {
    pub const ALL: [Phase; PHASE_COUNT] = [Phase::Serve, Phase::Return, Phase::Rally];

    pub fn of(rally_length: u16, agent_serving: bool) -> Phase {
        match (rally_length, agent_serving) {
            (0, true) => Phase::Serve,
            (0, false) => Phase::Return,
            _ => Phase::Rally,
        }
    }

    /// The valid actions of this phase, in id order.
    pub const fn actions(self) -> &'static [Action] {
        const SERVE: [Action; 3] =
            [Action::ServeFlatWide, Action::ServeFlatT, Action::ServeKickBody];
        const RETURN: [Action; 3] =
            [Action::ReturnAggressive, Action::ReturnNeutral, Action::ReturnBlock];
        const RALLY: [Action; 4] = [
            Action::RallyAggressive,
            Action::RallyNeutral,
            Action::ApproachNet,
            Action::DefensiveLob,
        ];
        match self {
            Phase::Serve => &SERVE,
            Phase::Return => &RETURN,
            Phase::Rally => &RALLY,
        }
    }

    /// The phase's valid-action mask over the ten action ids.
    pub fn mask(self) -> ActionMask {
        let mut mask = [false; ACTION_COUNT];
        for action in self.actions() {
            mask[action.id()] = true;
        }
        mask
    }

    pub const fn index(self) -> usize {
        self as usize
    }

    pub const fn name(self) -> &'static str {
        match self {
            Phase::Serve => "serve",
            Phase::Return => "return",
            Phase::Rally => "rally",
        }
    }
}

/// Which of the ten action ids are valid now.
pub type ActionMask = [bool; ACTION_COUNT];

/// The valid action with the highest value (the lowest id among equals): how every greedy
/// policy over Q-values chooses (the actors, the evaluator, the predictor, the Python package).
pub fn greedy_action(values: &[f32], mask: &ActionMask) -> Action {
    let mut best: Option<(usize, f32)> = None;
    for (id, (&value, &valid)) in values.iter().zip(mask).enumerate() {
        if valid && best.is_none_or(|(_, b)| value > b) {
            best = Some((id, value));
        }
    }
    let (id, _) = best.expect("a phase has at least one valid action");
    Action::from_id(id).expect("ten action ids")
}

impl fmt::Display for Phase {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}
