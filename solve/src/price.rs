//! The price of fatigue that the game's values imply: at a point's start, what a unit of each
//! player's fatigue is worth in match-win, against what the point at stake is worth (the value
//! after it is won less the value after it is lost). In the points reward's units (a point won
//! +1, lost -1) the price of fatigue `f` is `2 dV/df / (V(won) - V(lost))`: what a learner whose
//! horizon is the point needs to be told a point's end leaves behind (`--fatigue-price`).

use crate::game::Solution;

/// The values and slopes at one point's start (`fatigue_price`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FatiguePrice {
    /// The match-win there.
    pub value: f64,
    /// The match-win after the point won less after it lost, at the same fatigues.
    pub point: f64,
    /// dV / d(the opponent's fatigue), per unit of fatigue.
    pub opponent_slope: f64,
    /// dV / d(the agent's fatigue), per unit of fatigue.
    pub agent_slope: f64,
}

impl FatiguePrice {
    /// The price of the opponent's fatigue to the agent, in the points reward's units.
    pub fn opponent(&self) -> f64 {
        2.0 * self.opponent_slope / self.point
    }

    /// The price of the agent's own fatigue against it, in the points reward's units.
    pub fn agent(&self) -> f64 {
        -2.0 * self.agent_slope / self.point
    }
}

/// The price at score `s`, the opponent's grid point `j` and the agent's lattice point `i`, by
/// central differences one grid step wide (one-sided at the edges); `None` where a table needed
/// was let go, the match is over, or a player's fatigue cannot vary (a lattice or grid of one
/// point).
pub fn fatigue_price(solution: &Solution, s: usize, j: usize, i: usize) -> Option<FatiguePrice> {
    let [won, lost] = solution.chain.successors(s)?;
    let (rules, grid) = (&solution.spec.rules, &solution.spec.grid);
    let step = ((grid.spacing / rules.agent_unit).round() as usize).max(1);
    let slope = |below: (usize, usize), above: (usize, usize), width: f64| -> Option<f64> {
        Some((solution.value(s, above.0, above.1)? - solution.value(s, below.0, below.1)?) / width)
    };
    let (j0, j1) = (j.saturating_sub(1), (j + 1).min(grid.count - 1));
    let (i0, i1) = (i.saturating_sub(step), (i + step).min(rules.agent_cap));
    if j0 == j1 || i0 == i1 {
        return None;
    }
    Some(FatiguePrice {
        value: solution.value(s, j, i)?,
        point: solution.value(won, j, i)? - solution.value(lost, j, i)?,
        opponent_slope: slope((j0, i), (j1, i), (j1 - j0) as f64 * grid.spacing)?,
        agent_slope: slope((j, i0), (j, i1), (i1 - i0) as f64 * rules.agent_unit)?,
    })
}
