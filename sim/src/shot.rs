//! The outcome probabilities of one shot: base table, modifiers in the contract's order, clamp and
//! rescale. Shared by the match and by the oracle's dynamic programme.

use crate::action::Action;
use crate::rules::*;

/// Everything the outcome of a shot depends on besides the action, from the striker's side: the
/// agent's in the paper's mode; in the playing mode either player's, "agent" then meaning the
/// striker and "opponent" the receiver.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShotContext {
    /// Opponent skill in [0, 1].
    pub skill: f64,
    /// Agent fatigue minus opponent fatigue.
    pub fatigue_difference: f64,
    /// Both players have at least three points in the current game or tiebreak.
    pub pressure: bool,
    /// Shots the agent has already played in this point.
    pub rally_length: u16,
    pub agent_at_net: bool,
    pub opponent_at_net: bool,
    /// The striker faces a deep ball (the playing mode only; the paper's rules have no such
    /// factor).
    pub facing_deep: bool,
}

/// Probability that the shot wins the point now and that it loses the point now; the rally
/// continues with the remaining probability.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShotOdds {
    pub win: f64,
    pub lose: f64,
}

impl ShotOdds {
    pub fn carry_on(self) -> f64 {
        1.0 - self.win - self.lose
    }
}

/// The opponent's multipliers on win and lose probabilities, `(1 - f, 1 + f)`.
pub fn opponent_factors(skill: f64) -> (f64, f64) {
    let f = OPPONENT_SKILL_SCALE * (skill - OPPONENT_SKILL_CENTRE);
    (1.0 - f, 1.0 + f)
}

pub fn shot_odds(action: Action, context: &ShotContext) -> ShotOdds {
    let (opponent_win, opponent_lose) = opponent_factors(context.skill);
    shot_odds_with_opponent(action, context, opponent_win, opponent_lose)
}

/// The playing mode's skill factors on the striker's win and lose probabilities: the receiver's
/// `(1 - f, 1 + f)` times the striker's own `(1 + f, 1 - f)`.
pub fn striker_factors(striker_skill: f64, receiver_skill: f64) -> (f64, f64) {
    let (receiver_win, receiver_lose) = opponent_factors(receiver_skill);
    let (striker_lose, striker_win) = opponent_factors(striker_skill);
    (receiver_win * striker_win, receiver_lose * striker_lose)
}

/// `shot_odds` with the opponent factors precomputed (the match computes them once).
#[inline]
pub fn shot_odds_with_opponent(
    action: Action,
    context: &ShotContext,
    opponent_win: f64,
    opponent_lose: f64,
) -> ShotOdds {
    let (mut w, mut l) = BASE_OUTCOME[action.id()];
    w *= opponent_win;
    l *= opponent_lose;
    let d = context.fatigue_difference;
    w *= 1.0 - FATIGUE_WIN_SLOPE * d;
    l *= 1.0 + FATIGUE_LOSE_SLOPE * d;
    if context.pressure {
        w *= PRESSURE_WIN_FACTOR;
        l *= PRESSURE_LOSE_FACTOR;
    }
    if context.rally_length > LONG_RALLY {
        w *= LONG_RALLY_WIN_FACTOR;
        l *= LONG_RALLY_LOSE_FACTOR;
        if context.rally_length > VERY_LONG_RALLY {
            w *= VERY_LONG_RALLY_WIN_FACTOR;
            l *= VERY_LONG_RALLY_LOSE_FACTOR;
        }
    }
    if context.agent_at_net {
        match action {
            Action::ApproachNet => w *= NET_APPROACH_WIN_FACTOR,
            Action::RallyAggressive | Action::RallyNeutral => w *= NET_RALLY_WIN_FACTOR,
            _ => {}
        }
    }
    if context.opponent_at_net && action == Action::RallyAggressive {
        w *= OPPONENT_NET_AGGRESSIVE_FACTOR;
        l *= OPPONENT_NET_AGGRESSIVE_FACTOR;
    }
    if context.facing_deep {
        w *= DEEP_BALL_WIN_FACTOR;
        l *= DEEP_BALL_LOSE_FACTOR;
    }
    w = w.clamp(0.0, MAX_OUTCOME_PROBABILITY);
    l = l.clamp(0.0, MAX_OUTCOME_PROBABILITY);
    let total = w + l;
    if total > 1.0 {
        w *= RESCALED_OUTCOME_TOTAL / total;
        l *= RESCALED_OUTCOME_TOTAL / total;
    }
    ShotOdds { win: w, lose: l }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn neutral() -> ShotContext {
        ShotContext {
            skill: 0.5,
            fatigue_difference: 0.0,
            pressure: false,
            rally_length: 0,
            agent_at_net: false,
            opponent_at_net: false,
            facing_deep: false,
        }
    }

    fn assert_odds(odds: ShotOdds, win: f64, lose: f64) {
        assert!((odds.win - win).abs() < 1e-12, "win {} != {}", odds.win, win);
        assert!((odds.lose - lose).abs() < 1e-12, "lose {} != {}", odds.lose, lose);
    }

    #[test]
    fn neutral_context_gives_the_base_table() {
        for action in Action::ALL {
            let (w, l) = BASE_OUTCOME[action.id()];
            assert_odds(shot_odds(action, &neutral()), w, l);
        }
        assert_odds(shot_odds(Action::ServeFlatWide, &neutral()), 0.42, 0.13);
        assert_odds(shot_odds(Action::DefensiveLob, &neutral()), 0.06, 0.05);
    }

    /// Each modifier on its own and in combination, against values worked out by hand.
    #[test]
    fn modifiers_against_hand_computed_values() {
        let n = neutral();
        let cases = [
            // opponent: skill 0.9 gives f = 0.2 (w *= 0.8, l *= 1.2); skill 0.1 gives f = -0.2.
            (Action::ServeFlatWide, ShotContext { skill: 0.9, ..n }, 0.42 * 0.8, 0.13 * 1.2),
            (Action::RallyNeutral, ShotContext { skill: 0.1, ..n }, 0.09 * 1.2, 0.07 * 0.8),
            // fatigue: d = 0.5 gives w *= 0.85, l *= 1.2; d = -0.25 gives w *= 1.075, l *= 0.9.
            (
                Action::ReturnBlock,
                ShotContext { fatigue_difference: 0.5, ..n },
                0.09 * 0.85,
                0.06 * 1.2,
            ),
            (
                Action::ReturnBlock,
                ShotContext { fatigue_difference: -0.25, ..n },
                0.09 * 1.075,
                0.06 * 0.9,
            ),
            // pressure.
            (Action::ServeFlatT, ShotContext { pressure: true, ..n }, 0.40 * 0.95, 0.12 * 1.05),
            // long rallies: nothing up to 8, one factor from 9, both from 16.
            (Action::RallyNeutral, ShotContext { rally_length: 8, ..n }, 0.09, 0.07),
            (Action::RallyNeutral, ShotContext { rally_length: 9, ..n }, 0.09 * 0.98, 0.07 * 1.02),
            (Action::RallyNeutral, ShotContext { rally_length: 15, ..n }, 0.09 * 0.98, 0.07 * 1.02),
            (
                Action::RallyNeutral,
                ShotContext { rally_length: 16, pressure: true, ..n },
                0.09 * 0.95 * 0.98 * 0.95,
                0.07 * 1.05 * 1.02 * 1.05,
            ),
            // agent at the net: approach, aggressive and neutral rally shots win more; a lob not.
            (Action::ApproachNet, ShotContext { agent_at_net: true, ..n }, 0.14 * 1.15, 0.13),
            (Action::RallyAggressive, ShotContext { agent_at_net: true, ..n }, 0.16 * 1.1, 0.15),
            (Action::RallyNeutral, ShotContext { agent_at_net: true, ..n }, 0.09 * 1.1, 0.07),
            (Action::DefensiveLob, ShotContext { agent_at_net: true, ..n }, 0.06, 0.05),
            // opponent at the net: an aggressive rally shot both wins and loses more.
            (
                Action::RallyAggressive,
                ShotContext { opponent_at_net: true, ..n },
                0.16 * 1.1,
                0.15 * 1.1,
            ),
            (Action::RallyNeutral, ShotContext { opponent_at_net: true, ..n }, 0.09, 0.07),
        ];
        for (action, context, win, lose) in cases {
            assert_odds(shot_odds(action, &context), win, lose);
        }
    }

    // Within the model's range (skill and fatigues in [0, 1]) no probability leaves [0, 0.92] and
    // the two never sum past 1; the clamp and rescale are reached here with inputs outside it.
    #[test]
    fn clamp_without_rescale() {
        // w = 0.42 * (1 + 0.3 * 10) = 1.68 -> 0.92; l = 0.13 * (1 - 4) < 0 -> 0; sum below 1.
        let context = ShotContext { fatigue_difference: -10.0, ..neutral() };
        assert_odds(shot_odds(Action::ServeFlatWide, &context), 0.92, 0.0);
        // w = 0.42 * 0.75 * (1 - 1.2) < 0 -> 0; l = 0.13 * 1.25 * 2.6 = 0.4225.
        let context = ShotContext { skill: 1.0, fatigue_difference: 4.0, ..neutral() };
        assert_odds(shot_odds(Action::ServeFlatWide, &context), 0.0, 0.13 * 1.25 * 2.6);
    }

    #[test]
    fn clamp_then_rescale_to_point_nine_five() {
        // skill 10.5 gives f = 5 (w *= -4, l *= 6); d = 10 gives w *= -2, l *= 5.
        let context = ShotContext { skill: 10.5, fatigue_difference: 10.0, ..neutral() };
        // rally_aggressive: w = 0.16 * 8 -> 0.92, l = 0.15 * 30 -> 0.92; sum 1.84 -> 0.475 each.
        assert_odds(shot_odds(Action::RallyAggressive, &context), 0.475, 0.475);
        // defensive_lob: w = 0.06 * 8 = 0.48, l = 0.05 * 30 -> 0.92; sum 1.40 -> scaled by 0.95/1.4.
        let odds = shot_odds(Action::DefensiveLob, &context);
        assert_odds(odds, 0.48 * 0.95 / 1.40, 0.92 * 0.95 / 1.40);
        assert!((odds.win + odds.lose - 0.95).abs() < 1e-12);
    }
}
