//! Exact standings in the playing mode (`tennis_solve::point_game::Standing`): for each policy, its
//! match-win against its own best response (and so its exploitability) and against each style,
//! beside the equilibrium; random play and the equilibrium's own policy are always shown beside a
//! network. `tennis-evaluator standing` prints them; `watch` logs a snapshot's for runs against
//! playing opponents. And a policy's strategy map against a style, exactly.

use crate::figures::{style_map_figure, Figure, MapCell};
use crate::metrics::Summary;
use crate::sweep::SweepConfig;
use crate::trained::{Trained, TrainedPolicy};
use std::collections::BTreeMap;
use std::path::Path;
use tennis_dqn::checkpoint::load_playing_network;
use tennis_dqn::{playing_table, point_game_actions};
use tennis_sim::RewardMode;
use tennis_sim::{Action, BestOf, Opponent, Phase, ACTION_COUNT};
use tennis_solve::point_game::{style_side, table_side, uniform_side, Side, Standing, Visits};
use tennis_solve::{PointGame, PointNode};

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

/// The strategy map of a deterministic policy (one action per node of `PointNode::agent_nodes()`)
/// against `style` at `skill`, exactly: each cell (phase, at the net, pressure, rally length) holds
/// the nodes of the point game it covers (who serves, the opponent's position, the depth), each
/// weighted by how often the point reaches it in play against the style (`Visits`); the cell
/// shows the policy's choice and the best response's at its most reached node, and the regret
/// per decision there (the best response's value less the value of the policy's choice),
/// averaged by the same weights.
pub fn style_map_cells(actions: &[Action], style: Opponent, skill: f64) -> Vec<MapCell> {
    let policy = table_side(actions).expect("one valid action per agent node");
    let style_policy = style_side(style);
    let best = PointGame::solve(skill, Side::Optimise, Side::Fixed(&style_policy));
    let visits = Visits::of(skill, &policy, &style_policy);
    struct Cell {
        weight: f64,
        regret: f64,
        most: f64,
        action: Action,
        optimum: Action,
    }
    let mut cells: BTreeMap<(usize, bool, bool, u16), Cell> = BTreeMap::new();
    for (node, &action) in PointNode::agent_nodes().iter().zip(actions) {
        let weight = visits.at(node);
        if weight <= 0.0 {
            continue;
        }
        let optimum = best.best_action(node).expect("the agent optimised");
        let regret = best.action_value(node, optimum) - best.action_value(node, action);
        let key = (node.phase().index(), node.striker_at_net, node.pressure, node.shots);
        let cell = cells.entry(key).or_insert(Cell {
            weight: 0.0,
            regret: 0.0,
            most: 0.0,
            action,
            optimum,
        });
        cell.weight += weight;
        cell.regret += weight * regret;
        if weight > cell.most {
            (cell.most, cell.action, cell.optimum) = (weight, action, optimum);
        }
    }
    cells
        .into_iter()
        .map(|((phase, agent_at_net, pressure, rally_length), c)| MapCell {
            phase: Phase::ALL[phase],
            agent_at_net,
            pressure,
            rally_length,
            action: c.action,
            optimum: c.optimum,
            regret: c.regret / c.weight,
        })
        .collect()
}

/// A trained network against each style at one skill (fatigue off, as the exact game): its
/// sampled match-win beside its exact one, the best response's and the equilibrium's; and its
/// exact strategy map against one of them. The report page of a run against playing opponents
/// shows it for the run's newest checkpoint.
#[derive(Clone, Debug)]
pub struct AgainstStyles {
    pub name: String,
    pub skill: f64,
    /// Its exact standing at `skill` (its exploitability, at every score).
    pub standing: Standing,
    pub rows: Vec<StyleRow>,
    pub map_style: Opponent,
    pub map: Vec<MapCell>,
}

#[derive(Clone, Debug)]
pub struct StyleRow {
    pub style: Opponent,
    pub sampled: Summary,
    pub exact: f64,
    pub best_response: f64,
    pub equilibrium: f64,
}

impl AgainstStyles {
    /// `matches` per style from evaluation seed `seed`; the network shown both fatigues at 0.
    pub fn evaluate(
        checkpoint: &Path,
        skill: f64,
        matches: u64,
        seed: u64,
        best_of: BestOf,
        map_style: Opponent,
    ) -> anyhow::Result<AgainstStyles> {
        let trained = TrainedPolicy::load(checkpoint)?;
        let network = load_playing_network(checkpoint)?;
        let standing = playing_table(&network, 0.0, best_of).standing(skill);
        let equilibrium = reference_standings(skill, best_of).remove(1).standing;
        let mut rows = Vec::new();
        for style in Opponent::STYLES {
            let config = SweepConfig {
                matches,
                seed,
                best_of,
                reward_mode: RewardMode::Points,
                fatigue: false,
                opponent: style,
            };
            let sampled = trained.sweep(&[skill], &config)?.remove(0).summary;
            let side = style_side(style);
            let best = PointGame::solve(skill, Side::Optimise, Side::Fixed(&side));
            rows.push(StyleRow {
                style,
                sampled,
                exact: standing.against_styles[style.name()],
                best_response: best.match_win(best_of),
                equilibrium: equilibrium.against_styles[style.name()],
            });
        }
        let map = style_map_cells(&point_game_actions(&network, 0.0), map_style, skill);
        Ok(AgainstStyles { name: trained.name, skill, standing, rows, map_style, map })
    }

    /// The table (match-win %, 95% Wilson interval for the sampled one).
    pub fn markdown(&self) -> String {
        let mut text = format!(
            "\n## {} against each style at skill {:.2} (fatigue off; match-win %)\n\n\
             Exploitability, exactly at every score: {:.2} points (its best response's match-win \
             {:.2}%, the equilibrium's {:.2}%). Against each style: its sampled match-win, its \
             exact one, the style's best response's and the equilibrium policy's.\n\n\
             | style | sampled (95% CI) | matches | exact | best response | equilibrium |\n\
             |---|---|---|---|---|---|\n",
            self.name,
            self.skill,
            100.0 * self.standing.exploitability,
            100.0 * self.standing.against_best_response,
            100.0 * self.standing.equilibrium
        );
        for row in &self.rows {
            let (low, high) = row.sampled.win_ci95;
            text.push_str(&format!(
                "| {} | {:.2} ({:.2}–{:.2}) | {} | {:.2} | {:.2} | {:.2} |\n",
                row.style,
                100.0 * row.sampled.win_rate,
                100.0 * low,
                100.0 * high,
                row.sampled.matches,
                100.0 * row.exact,
                100.0 * row.best_response,
                100.0 * row.equilibrium
            ));
        }
        text
    }

    pub fn map_figure(&self) -> anyhow::Result<Figure> {
        style_map_figure(&self.name, self.map_style, self.skill, &self.map)
    }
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

    #[test]
    fn the_best_response_has_no_regret_on_its_map_and_another_policy_has_some() {
        let skill = 0.5;
        let style = Opponent::Baseliner;
        let side = style_side(style);
        let best = PointGame::solve(skill, Side::Optimise, Side::Fixed(&side));
        let nodes = PointNode::agent_nodes();
        let own: Vec<Action> = nodes.iter().map(|n| best.best_action(n).unwrap()).collect();
        let cells = style_map_cells(&own, style, skill);
        assert!(cells.iter().any(|c| c.phase == Phase::Rally && c.agent_at_net));
        assert!(cells.iter().all(|c| c.regret.abs() < 1e-12 && c.action == c.optimum));
        // Always the phase's first action: it serves flat and wide where the best response does
        // too, and regrets elsewhere.
        let first: Vec<Action> = nodes.iter().map(|n| n.phase().actions()[0]).collect();
        let cells = style_map_cells(&first, style, skill);
        assert!(cells.iter().any(|c| c.regret > 1e-4 && c.action != c.optimum));
        assert!(cells.iter().all(|c| c.regret >= -1e-12));
    }
}
