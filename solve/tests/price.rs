//! The price of fatigue (`fatigue_price`): the central differences of the solved values (one-sided
//! at the edges), a tired opponent worth something to the agent and its own fatigue worth
//! something against it; none where a player's fatigue cannot vary.

use tennis_sim::BestOf;
use tennis_solve::{fatigue_price, solve, FatigueRules, GameSpec, OpponentGrid, Rounding};

#[test]
fn with_fatigue_each_player_s_fatigue_is_priced_by_the_values_slopes() {
    // Coarse rules (the agent's fatigue in units of 0.05, cap 0.2; the opponent's on a grid of
    // 0.01, cap 0.2), best of one: solved in a moment.
    let rules = FatigueRules {
        agent_unit: 0.05,
        agent_steps: [1, 2, 1, 2, 1, 1, 2, 1, 2, 1],
        agent_recovery: 1,
        agent_cap: 4,
        opponent_intensity: 0.05,
        opponent_rally_coefficient: 0.2,
        opponent_recovery: 0.05,
        opponent_cap: 0.2,
    };
    let spec = GameSpec {
        skill: 0.9,
        best_of: BestOf::One,
        rules,
        grid: OpponentGrid::new(0.01, 0.2),
        tolerance: 1e-13,
    };
    let solution = solve(&spec, Rounding::Interpolate, |_| true);
    // At the start, fresh (one-sided differences: one grid step up each way), and in the middle
    // of both ranges (central ones).
    for (j, i, width_j, width_i, below_j, below_i) in
        [(0, 0, 0.01, 0.05, 0, 0), (10, 2, 0.02, 0.1, 9, 1)]
    {
        let price = fatigue_price(&solution, 0, j, i).expect("the start is kept");
        let v = |j: usize, i: usize| solution.value(0, j, i).unwrap();
        let above_j = if j == 0 { 1 } else { j + 1 };
        let above_i = if i == 0 { 1 } else { i + 1 };
        assert!((price.opponent_slope - (v(above_j, i) - v(below_j, i)) / width_j).abs() < 1e-12);
        assert!((price.agent_slope - (v(j, above_i) - v(j, below_i)) / width_i).abs() < 1e-12);
        assert!(price.opponent() > 0.0 && price.agent() > 0.0, "{price:?}");
    }
    let fatigue_free =
        solve(&GameSpec::fatigue_free(0.9, BestOf::One), Rounding::Interpolate, |_| true);
    assert_eq!(fatigue_price(&fatigue_free, 0, 0, 0), None, "the agent's fatigue is always 0");
}
