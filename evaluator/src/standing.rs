//! Exact standings in the playing mode (`tennis_sim::point_game::Standing`): for each policy, its
//! match-win against its own best response (and so its exploitability) and against each style,
//! beside the equilibrium; random play and the equilibrium's own policy are always shown beside a
//! network. `tennis-evaluator standing` prints them; `watch` logs a snapshot's for runs against
//! playing opponents.

use tennis_sim::point_game::{uniform_side, Side, Standing};
use tennis_sim::{BestOf, Opponent, PointGame, PointNode, ACTION_COUNT};

/// A named policy's standing at one skill.
pub struct StandingRow {
    pub policy: String,
    pub standing: Standing,
}

/// Random play's and the equilibrium's standings at `skill`: what a network is shown beside.
pub fn reference_standings(skill: f64, best_of: BestOf) -> Vec<StandingRow> {
    let equilibrium = PointGame::solve(skill, Side::Optimise, Side::Optimise);
    let equilibrium_side = move |node: &PointNode| {
        let mut p = [0.0; ACTION_COUNT];
        p[equilibrium.best_action(node).expect("both sides optimised").id()] = 1.0;
        p
    };
    vec![
        StandingRow {
            policy: "random".into(),
            standing: Standing::of(&uniform_side, skill, best_of),
        },
        StandingRow {
            policy: "equilibrium".into(),
            standing: Standing::of(&equilibrium_side, skill, best_of),
        },
    ]
}

/// A markdown table of standings (match-win in %, exploitability in points).
pub fn standing_table(rows: &[StandingRow]) -> String {
    let styles: Vec<&str> = Opponent::STYLES.iter().map(|s| s.name()).collect();
    let mut table = format!(
        "| policy | skill | against its best response | exploitability (points) | equilibrium | {} |\n|---|---|---|---|---|{}\n",
        styles.iter().map(|s| format!("against {s}")).collect::<Vec<_>>().join(" | "),
        "---|".repeat(styles.len())
    );
    for row in rows {
        let s = &row.standing;
        let against: Vec<String> =
            styles.iter().map(|name| format!("{:.2}", 100.0 * s.against_styles[*name])).collect();
        table.push_str(&format!(
            "| {} | {:.2} | {:.2} | {:.2} | {:.2} | {} |\n",
            row.policy,
            s.skill,
            100.0 * s.against_best_response,
            100.0 * s.exploitability,
            100.0 * s.equilibrium,
            against.join(" | ")
        ));
    }
    table
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_equilibrium_is_unexploitable_and_random_play_is_not() {
        let rows = reference_standings(0.5, BestOf::Three);
        let (random, equilibrium) = (&rows[0].standing, &rows[1].standing);
        assert!(equilibrium.exploitability.abs() < 1e-9, "{}", equilibrium.exploitability);
        assert!(random.exploitability > 0.1, "{}", random.exploitability);
        let table = standing_table(&rows);
        assert!(table.contains("| random | 0.50 |") && table.contains("against net-rusher"));
    }
}
