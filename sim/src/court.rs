//! Where the players stand and how deep the ball lands: the court facts a shot changes, and how
//! it changes them.

use crate::action::Action;
use serde::{Deserialize, Serialize};

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[repr(u8)]
pub enum Position {
    Baseline = 0,
    Midcourt = 1,
    Net = 2,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[repr(u8)]
pub enum BallDepth {
    Short = 0,
    Neutral = 1,
    Deep = 2,
}

/// Both players' positions and the ball's depth.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Court {
    pub agent: Position,
    pub opponent: Position,
    pub depth: BallDepth,
}

impl Court {
    /// Every point starts with both players at the baseline and a neutral ball.
    pub const POINT_START: Court = Court {
        agent: Position::Baseline,
        opponent: Position::Baseline,
        depth: BallDepth::Neutral,
    };

    /// Whether the agent is at the net after its shot `action` keeps the rally going, from the
    /// net or from the baseline (the opponent at the baseline, as against the paper's opponent).
    pub fn agent_at_net_after(action: Action, at_net: bool) -> bool {
        let agent = if at_net { Position::Net } else { Position::Baseline };
        Court { agent, ..Court::POINT_START }.after(action).agent == Position::Net
    }

    /// The court after the agent's shot `action`, when the rally goes on.
    pub fn after(self, action: Action) -> Court {
        match action {
            Action::ApproachNet => Court { agent: Position::Net, depth: BallDepth::Deep, ..self },
            Action::DefensiveLob => Court {
                agent: Position::Baseline,
                opponent: Position::Baseline,
                depth: BallDepth::Deep,
            },
            Action::RallyAggressive => Court { depth: BallDepth::Deep, ..self },
            Action::RallyNeutral => Court { depth: BallDepth::Neutral, ..self },
            _ => self,
        }
    }
}
