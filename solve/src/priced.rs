//! What pricing fatigue can reach, exactly: the best play of each point for its own result plus a
//! price on the fatigues it leaves (the learner's `--fatigue-price` objective with the point as
//! the horizon: `±1 + P F` at the point's end, `F = g(opponent's) - g(agent's)`,
//! `g(f) = f - f^3 / 3`), solved for every state of the point and both fatigues, then valued in
//! the game as played beside the game's optimum and the point optimum. It separates the
//! objective from the learner: a network that learns a priced objective perfectly plays this.

use crate::game::{decisions_for, FatiguePolicy, GameSpec, Probe, Table};

/// The fatigues' potential in units of the price (the learner's `fatigue_potential`).
pub fn fatigue_potential(agent: f64, opponent: f64) -> f64 {
    let g = |f: f64| f - f * f * f / 3.0;
    g(opponent) - g(agent)
}

/// The point's terminal values `±1 + price F` over the grid and the lattice: (won, lost).
fn terminals(spec: &GameSpec, price: f64) -> [Table; 2] {
    let rules = &spec.rules;
    let width = rules.agent_cap + 1;
    [1.0, -1.0].map(|result| {
        let values = (0..spec.grid.count)
            .flat_map(|j| (0..width).map(move |i| (j, i)))
            .map(|(j, i)| {
                let agent = i as f64 * rules.agent_unit;
                result + price * fatigue_potential(agent, spec.grid.value(j))
            })
            .collect();
        Table::Values(values)
    })
}

/// The best play of every point for `±1 + price F` at its end, by the kind of point (pressure,
/// serving) and the opponent's grid point at its start.
pub fn priced_policy(spec: &GameSpec, price: f64) -> FatiguePolicy {
    let [won, lost] = terminals(spec, price);
    let decisions = [false, true].map(|pressure| {
        [false, true].map(|serving| {
            (0..spec.grid.count)
                .map(|j| decisions_for(spec, [pressure, serving], [&won, &lost], j, None))
                .collect()
        })
    });
    FatiguePolicy { decisions }
}

/// Every action's priced value at `probe`'s state of a normal point the agent serves, the
/// opponent at grid point `j` at its start: `E[±1 + price F(end)]` under the priced best play
/// after the shot (the learner's shaped values, which also subtract the state's own `price F`).
pub fn priced_action_values(spec: &GameSpec, price: f64, j: usize, probe: &mut Probe) {
    let [won, lost] = terminals(spec, price);
    decisions_for(spec, [false, true], [&won, &lost], j, Some(probe));
}
