//! Where the players stand and how deep the ball lands: the two court facts a shot changes.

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
