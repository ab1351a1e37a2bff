//! Every number of the match model (explained in `docs/simulator.md`), each named once.

use crate::action::{Action, ACTION_COUNT};

/// Base probability of winning and of losing the point with each action, in action-id order.
pub const BASE_OUTCOME: [(f64, f64); ACTION_COUNT] = [
    (0.42, 0.13), // serve_flat_wide
    (0.40, 0.12), // serve_flat_t
    (0.28, 0.08), // serve_kick_body
    (0.20, 0.18), // return_aggressive
    (0.14, 0.10), // return_neutral
    (0.09, 0.06), // return_block
    (0.16, 0.15), // rally_aggressive
    (0.09, 0.07), // rally_neutral
    (0.14, 0.13), // approach_net
    (0.06, 0.05), // defensive_lob
];

/// Fatigue each action adds to the agent, in action-id order.
pub const AGENT_INTENSITY: [f64; ACTION_COUNT] =
    [0.022, 0.022, 0.018, 0.024, 0.020, 0.016, 0.028, 0.020, 0.030, 0.018];

/// Opponent skill modifier: `f = OPPONENT_SKILL_SCALE * (skill - OPPONENT_SKILL_CENTRE)`.
pub const OPPONENT_SKILL_SCALE: f64 = 0.5;
pub const OPPONENT_SKILL_CENTRE: f64 = 0.5;

/// Fatigue modifier: `w *= 1 - FATIGUE_WIN_SLOPE * d`, `l *= 1 + FATIGUE_LOSE_SLOPE * d`.
pub const FATIGUE_WIN_SLOPE: f64 = 0.3;
pub const FATIGUE_LOSE_SLOPE: f64 = 0.4;

/// A point is a pressure point when both players have at least this many points in the game.
pub const PRESSURE_POINTS: u16 = 3;
pub const PRESSURE_WIN_FACTOR: f64 = 0.95;
pub const PRESSURE_LOSE_FACTOR: f64 = 1.05;

/// Rally lengths (before the shot) beyond which long-rally factors apply.
pub const LONG_RALLY: u16 = 8;
pub const LONG_RALLY_WIN_FACTOR: f64 = 0.98;
pub const LONG_RALLY_LOSE_FACTOR: f64 = 1.02;
pub const VERY_LONG_RALLY: u16 = 15;
pub const VERY_LONG_RALLY_WIN_FACTOR: f64 = 0.95;
pub const VERY_LONG_RALLY_LOSE_FACTOR: f64 = 1.05;

/// Agent at the net: approach_net wins more, and so do rally_aggressive and rally_neutral.
pub const NET_APPROACH_WIN_FACTOR: f64 = 1.15;
pub const NET_RALLY_WIN_FACTOR: f64 = 1.1;
/// Opponent at the net: rally_aggressive both wins and loses more.
pub const OPPONENT_NET_AGGRESSIVE_FACTOR: f64 = 1.1;

/// Each outcome probability is clamped to `[0, MAX_OUTCOME_PROBABILITY]`; if they then sum past 1,
/// both are rescaled so that they sum to `RESCALED_OUTCOME_TOTAL`.
pub const MAX_OUTCOME_PROBABILITY: f64 = 0.92;
pub const RESCALED_OUTCOME_TOTAL: f64 = 0.95;

/// Opponent fatigue per shot: `OPPONENT_INTENSITY * (1 + OPPONENT_RALLY_COEFFICIENT * rally)`.
pub const OPPONENT_INTENSITY: f64 = 0.020;
pub const OPPONENT_RALLY_COEFFICIENT: f64 = 0.002;
/// Both players recover this much fatigue when a point ends.
pub const POINT_RECOVERY: f64 = 0.025;
pub const MAX_FATIGUE: f64 = 1.0;

/// The playing opponent's mode (`Opponent::Style`): both players strike in turn and each shot is
/// scaled by both skills, the striker's `f(striker)` raising its win odds and lowering its loss
/// odds as the receiver's `f(receiver)` does the reverse. The agent's skill there: the paper's
/// agent, neutral (`f = 0`).
pub const AGENT_SKILL: f64 = 0.5;
/// Playing mode only: a striker facing a deep ball wins less and loses more.
pub const DEEP_BALL_WIN_FACTOR: f64 = 0.9;
pub const DEEP_BALL_LOSE_FACTOR: f64 = 1.1;

/// Scoring.
pub const GAME_POINTS: u16 = 4;
pub const TIEBREAK_POINTS: u16 = 7;
pub const SET_GAMES: u8 = 6;
pub const WIN_MARGIN: u16 = 2;

/// Episode limits: training matches are truncated here; evaluation plays to the end, with a cap
/// that is only a safety net and is reported whenever it is hit.
pub const TRAINING_MAX_STEPS: u32 = 750;
pub const EVALUATION_SAFETY_CAP_STEPS: u32 = 200_000;

/// Reward of the `paper` mode.
pub mod paper_reward {
    pub const RALLY_CONTINUES: f64 = 0.05;
    pub const POINT_WON: f64 = 1.0;
    pub const WON_AT_GAME_POINT_EITHER: f64 = 0.7;
    pub const RETURN_WON_AT_GAME_POINT: f64 = 0.8;
    pub const RETURN_WON: f64 = 0.4;
    pub const SERVE_WON_AT_GAME_POINT: f64 = 0.3;
    pub const WON_LONG_RALLY: f64 = 0.4;
    /// Rally lengths (before the shot) beyond which a won point earns `WON_LONG_RALLY`.
    pub const LONG_RALLY: u16 = 6;
    pub const POINT_LOST: f64 = -1.0;
    pub const LOST_AT_OPPONENT_GAME_POINT: f64 = -0.4;
    pub const SERVE_LOST_AT_OPPONENT_GAME_POINT: f64 = -0.5;
    pub const LOST_AGGRESSIVELY: f64 = 0.2;
    /// Game-point threshold of the reward rules: a player with at least this many points.
    pub const GAME_POINT: u16 = 3;
}

/// Added to the logged episode return (never to a transition reward) of a truncated match.
pub const TRUNCATION_RETURN_PENALTY: f64 = -1.0;

/// Whether losing the point with this action earns the `LOST_AGGRESSIVELY` consolation.
pub const fn is_aggressive(action: Action) -> bool {
    matches!(
        action,
        Action::ServeFlatWide
            | Action::ServeFlatT
            | Action::ReturnAggressive
            | Action::RallyAggressive
            | Action::ApproachNet
    )
}

/// The opponent styles of the playing mode: each a stochastic policy, a probability per action of
/// the phase (in id order) for each kind of shot it faces. Rows: serve (flat wide, flat T, kick);
/// return (aggressive, neutral, block); rally from the baseline against a baseline player, from
/// the baseline against a net player, and at the net (aggressive, neutral, approach, lob).
pub mod styles {
    #[derive(Clone, Copy, Debug, PartialEq)]
    pub struct StyleTable {
        pub serve: [f64; 3],
        pub ret: [f64; 3],
        pub rally_baseline: [f64; 4],
        pub rally_against_net: [f64; 4],
        pub rally_at_net: [f64; 4],
    }

    /// Stays back, rallies neutral, rarely approaches.
    pub const BASELINER: StyleTable = StyleTable {
        serve: [0.3, 0.3, 0.4],
        ret: [0.2, 0.6, 0.2],
        rally_baseline: [0.3, 0.6, 0.05, 0.05],
        rally_against_net: [0.6, 0.2, 0.0, 0.2],
        rally_at_net: [0.3, 0.5, 0.1, 0.1],
    };
    /// Attacks the return and comes in at every chance.
    pub const NET_RUSHER: StyleTable = StyleTable {
        serve: [0.4, 0.4, 0.2],
        ret: [0.5, 0.3, 0.2],
        rally_baseline: [0.2, 0.2, 0.55, 0.05],
        rally_against_net: [0.5, 0.2, 0.1, 0.2],
        rally_at_net: [0.4, 0.2, 0.35, 0.05],
    };
    /// Safe serves, blocked returns, long rallies and lobs against a net player.
    pub const COUNTERPUNCHER: StyleTable = StyleTable {
        serve: [0.15, 0.15, 0.7],
        ret: [0.1, 0.4, 0.5],
        rally_baseline: [0.1, 0.6, 0.05, 0.25],
        rally_against_net: [0.5, 0.1, 0.0, 0.4],
        rally_at_net: [0.2, 0.6, 0.1, 0.1],
    };
    /// The adaptive opponent (`Opponent::Adaptive`): it plays the baseliner's table and changes
    /// rows within a match against what the agent has done so far. Once the agent has played at
    /// least `ADAPTIVE_MIN_SHOTS` rally shots of which more than `ADAPTIVE_APPROACH_SHARE`
    /// approached, it stays back (`STAY_BACK`, its baseline rally) and lobs and passes the net
    /// player (`PUNISH_NET`); once the agent has played at least `ADAPTIVE_MIN_SHOTS` returns of
    /// which more than `ADAPTIVE_BLOCK_SHARE` were blocked, it attacks: flat serves
    /// (`ATTACK_SERVE`) and, unless it is staying back, approaches (`ATTACK_RALLY`).
    pub const ADAPTIVE_MIN_SHOTS: u64 = 20;
    pub const ADAPTIVE_APPROACH_SHARE: f64 = 0.25;
    pub const ADAPTIVE_BLOCK_SHARE: f64 = 0.5;
    pub const STAY_BACK: [f64; 4] = [0.3, 0.7, 0.0, 0.0];
    pub const PUNISH_NET: [f64; 4] = [0.4, 0.0, 0.0, 0.6];
    pub const ATTACK_SERVE: [f64; 3] = [0.5, 0.5, 0.0];
    pub const ATTACK_RALLY: [f64; 4] = [0.3, 0.2, 0.45, 0.05];

    /// Flat first serves and aggressive baseline play.
    pub const BIG_SERVER: StyleTable = StyleTable {
        serve: [0.5, 0.45, 0.05],
        ret: [0.4, 0.4, 0.2],
        rally_baseline: [0.5, 0.35, 0.1, 0.05],
        rally_against_net: [0.6, 0.2, 0.0, 0.2],
        rally_at_net: [0.5, 0.3, 0.15, 0.05],
    };
}
