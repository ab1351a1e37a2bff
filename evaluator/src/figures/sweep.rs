//! The figures of a sweep: win rate, return, serve and return points won and defensive actions
//! against skill, the action distribution per phase, the skill-by-action heatmap and the
//! strategy map, the random policy and the optimum beside every agent.

use super::kit::*;
use super::Figure;
use crate::metrics::StrategyCell;
use crate::sweep::SkillResult;
use plotters::prelude::*;
use std::collections::BTreeMap;
use tennis_sim::decisions::STATIONARY_RALLY;
use tennis_sim::{Action, Opponent, Phase};

/// Canvases: two panels side by side; the action distribution; one heatmap panel per policy; the
/// strategy map.
const PANEL_PAIR_SIZE: (u32, u32) = (1200, 500);
const ACTION_DISTRIBUTION_SIZE: (u32, u32) = (1300, 480);
const HEATMAP_PANEL: (u32, u32) = (700, 560);
const STRATEGY_MAP_SIZE: (u32, u32) = (1500, 560);

fn win_rate_figure(results: &[SkillResult], policies: &[PolicyRows<'_>]) -> anyhow::Result<Figure> {
    let curves = rate_curves(
        policies,
        |r| ((r.summary.win_rate * r.summary.matches as f64).round() as u64, r.summary.matches),
        false,
        "",
    );
    svg_figure("win_rate", "Match win rate against opponent skill".into(), SIZE, |root| {
        let axes = Axes {
            legend: SeriesLabelPosition::LowerLeft,
            ..Axes::skills(
                "Match win rate (%, 95% Wilson band) against opponent skill",
                "match win %",
                skill_range(results),
                0.0..1.02,
                true,
            )
        };
        draw_curves(root, &axes, &curves)
    })
}

fn return_figure(results: &[SkillResult], policies: &[PolicyRows<'_>]) -> anyhow::Result<Figure> {
    let curves: Vec<Curve> = policies
        .iter()
        .map(|p| Curve {
            name: p.name.to_string(),
            colour: p.colour,
            dashed: p.baseline,
            points: p
                .rows
                .iter()
                .map(|r| {
                    let s = &r.summary;
                    let half = 1.96 * s.return_sd / (s.matches.max(1) as f64).sqrt();
                    (r.skill, s.return_mean, Some((s.return_mean - half, s.return_mean + half)))
                })
                .collect(),
        })
        .collect();
    let ys: Vec<f64> = curves
        .iter()
        .flat_map(|c| c.points.iter().flat_map(|p| [p.1, p.2.unwrap().0, p.2.unwrap().1]))
        .collect();
    let reward = results
        .first()
        .map_or_else(String::new, |r| format!("{:?}", r.config.reward_mode).to_lowercase());
    svg_figure("return", "Mean return against opponent skill".into(), SIZE, |root| {
        let caption = format!("Mean return per match ({reward} reward; 95% band of the mean)");
        let axes =
            Axes::skills(&caption, "return", skill_range(results), value_range(ys.iter()), false);
        draw_curves(root, &axes, &curves)
    })
}

fn serve_return_figure(
    results: &[SkillResult],
    policies: &[PolicyRows<'_>],
) -> anyhow::Result<Figure> {
    let serve = rate_curves(
        policies,
        |r| (r.summary.serve_points.total().won, r.summary.serve_points.total().played),
        false,
        "",
    );
    let ret = rate_curves(
        policies,
        |r| (r.summary.return_points.total().won, r.summary.return_points.total().played),
        false,
        "",
    );
    let all = || serve.iter().chain(&ret).flat_map(|c| c.points.iter().map(|p| &p.1));
    let y = value_range(all());
    svg_figure(
        "serve_return",
        "Serve and return points won against skill".into(),
        PANEL_PAIR_SIZE,
        |root| {
            let (left, right) = root.split_horizontally(600);
            let axes = |caption| {
                Axes::skills(caption, "points won %", skill_range(results), y.clone(), true)
            };
            draw_curves(&left, &axes("Serve points won (serve efficiency)"), &serve)?;
            draw_curves(&right, &axes("Return points won (return efficiency)"), &ret)
        },
    )
}

/// Decisions of a phase in one result, and those that took `action`.
fn usage_counts(r: &SkillResult, action: Action) -> (u64, u64) {
    let counts = &r.summary.action_counts;
    let of = |a: &Action| counts.get(a.name()).copied().unwrap_or(0);
    (of(&action), action.phase().actions().iter().map(of).sum())
}

fn defensive_figure(
    results: &[SkillResult],
    policies: &[PolicyRows<'_>],
) -> anyhow::Result<Figure> {
    let block = rate_curves(policies, |r| usage_counts(r, Action::ReturnBlock), false, "");
    let lob = rate_curves(policies, |r| usage_counts(r, Action::DefensiveLob), false, "");
    svg_figure("defensive", "Defensive actions against skill".into(), PANEL_PAIR_SIZE, |root| {
        let (left, right) = root.split_horizontally(600);
        let axes = |caption| Axes {
            legend: SeriesLabelPosition::MiddleRight,
            ..Axes::skills(
                caption,
                "share of the phase's decisions %",
                skill_range(results),
                0.0..1.02,
                true,
            )
        };
        draw_curves(&left, &axes("return_block among returns (%)"), &block)?;
        draw_curves(&right, &axes("defensive_lob among rally shots (%)"), &lob)
    })
}

fn action_distribution_figure(policies: &[PolicyRows<'_>], skill: f64) -> anyhow::Result<Figure> {
    let chosen = at_skill(policies, skill);
    let shown = chosen.first().map_or(skill, |(_, r)| r.skill);
    let slots = chosen.len() as i32 + 1;
    svg_figure(
        "action_distribution",
        format!("Action distribution per phase at skill {shown:.2}"),
        ACTION_DISTRIBUTION_SIZE,
        |root| {
            let panels = root.split_evenly((1, 3));
            for (panel, phase) in panels.iter().zip(Phase::ALL) {
                let actions = phase.actions();
                let n = actions.len() as i32 * slots;
                let caption = format!("{phase} at skill {shown:.2} (% of the phase's decisions)");
                let mut chart = ChartBuilder::on(panel)
                    .caption(caption, (FONT, 15))
                    .margin(10)
                    .x_label_area_size(36)
                    .y_label_area_size(44)
                    .build_cartesian_2d((0..n - 1).into_segmented(), 0.0..1.05f64)?;
                let label = |v: &SegmentValue<i32>| match v {
                    SegmentValue::CenterOf(i) if i % slots == (slots - 1) / 2 => {
                        actions.get((i / slots) as usize).map_or("", |a| short_name(*a)).to_string()
                    }
                    _ => String::new(),
                };
                chart
                    .configure_mesh()
                    .disable_x_mesh()
                    .x_labels(n as usize)
                    .x_label_formatter(&label)
                    .y_label_formatter(&|v| format!("{:.0}", 100.0 * v))
                    .draw()?;
                for (j, (policy, result)) in chosen.iter().enumerate() {
                    let bars = actions
                        .iter()
                        .enumerate()
                        .filter(|(_, &a)| usage_counts(result, a).0 > 0)
                        .map(|(i, &a)| {
                            let (k, total) = usage_counts(result, a);
                            let x = i as i32 * slots + j as i32;
                            Rectangle::new(
                                [
                                    (SegmentValue::Exact(x), 0.0),
                                    (SegmentValue::Exact(x + 1), k as f64 / total.max(1) as f64),
                                ],
                                policy.colour.mix(if policy.baseline { 0.6 } else { 0.9 }).filled(),
                            )
                        });
                    let colour = policy.colour;
                    chart.draw_series(bars)?.label(policy.name.clone()).legend(move |(x, y)| {
                        Rectangle::new([(x, y - 5), (x + 12, y + 5)], colour.filled())
                    });
                }
                chart
                    .configure_series_labels()
                    .position(SeriesLabelPosition::UpperRight)
                    .background_style(WHITE.mix(0.85))
                    .border_style(BLACK.mix(0.4))
                    .label_font((FONT, 11))
                    .draw()?;
            }
            Ok(())
        },
    )
}

fn heatmap_figure(policies: &[PolicyRows<'_>]) -> anyhow::Result<Figure> {
    let width = HEATMAP_PANEL.0 * policies.len().max(1) as u32;
    svg_figure(
        "heatmap",
        "Action usage by skill (heatmap)".into(),
        (width, HEATMAP_PANEL.1),
        |root| {
            let panels = root.split_evenly((1, policies.len().max(1)));
            for (panel, policy) in panels.iter().zip(policies) {
                let rows = policy.rows.len() as i32;
                let caption = format!("{}: share within the phase (%)", policy.name);
                let mut chart = ChartBuilder::on(panel)
                    .caption(caption, (FONT, 15))
                    .margin(10)
                    .x_label_area_size(30)
                    .y_label_area_size(44)
                    .build_cartesian_2d(
                        (0..Action::ALL.len() as i32 - 1).into_segmented(),
                        (0..rows - 1).into_segmented(),
                    )?;
                let skills: Vec<f64> = policy.rows.iter().map(|r| r.skill).collect();
                chart
                    .configure_mesh()
                    .disable_mesh()
                    .x_labels(Action::ALL.len())
                    .y_labels(rows as usize)
                    .x_label_style((FONT, 10))
                    .x_label_formatter(&|v| match v {
                        SegmentValue::CenterOf(i) => {
                            Action::ALL.get(*i as usize).map_or("", |a| short_name(*a)).to_string()
                        }
                        _ => String::new(),
                    })
                    .y_label_formatter(&|v| match v {
                        SegmentValue::CenterOf(i) => {
                            skills.get(*i as usize).map_or(String::new(), |s| format!("{s:.2}"))
                        }
                        _ => String::new(),
                    })
                    .draw()?;
                for (row, result) in policy.rows.iter().enumerate() {
                    let row = row as i32;
                    for (column, &action) in Action::ALL.iter().enumerate() {
                        let (k, total) = usage_counts(result, action);
                        let share = k as f64 / total.max(1) as f64;
                        let column = column as i32;
                        chart.draw_series(std::iter::once(Rectangle::new(
                            [
                                (SegmentValue::Exact(column), SegmentValue::Exact(row)),
                                (SegmentValue::Exact(column + 1), SegmentValue::Exact(row + 1)),
                            ],
                            shade(AGENT_COLOURS[0], share).filled(),
                        )))?;
                        let text_colour = if share > 0.6 { WHITE } else { BLACK };
                        chart.draw_series(std::iter::once(Text::new(
                            format!("{:.0}", 100.0 * share),
                            (SegmentValue::CenterOf(column), SegmentValue::CenterOf(row)),
                            centred(11).color(&text_colour),
                        )))?;
                    }
                }
            }
            Ok(())
        },
    )
}

/// The strategy map's rows: (phase, at the net, pressure) and their labels.
const MAP_ROWS: [(Phase, bool, bool, &str); 8] = [
    (Phase::Serve, false, false, "serve"),
    (Phase::Serve, false, true, "serve, pressure"),
    (Phase::Return, false, false, "return"),
    (Phase::Return, false, true, "return, pressure"),
    (Phase::Rally, false, false, "rally, baseline"),
    (Phase::Rally, false, true, "baseline, pressure"),
    (Phase::Rally, true, false, "rally, net"),
    (Phase::Rally, true, true, "net, pressure"),
];

/// Regret (pp) at which a cell is fully coloured.
const MAP_FULL_REGRET: f64 = 0.01;

/// One cell of a strategy map: the policy's action there, the optimum's, and the mean regret per
/// decision (point-win probability given up).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MapCell {
    pub phase: Phase,
    pub agent_at_net: bool,
    pub pressure: bool,
    /// Capped at `STATIONARY_RALLY`.
    pub rally_length: u16,
    pub action: Action,
    pub optimum: Action,
    pub regret: f64,
}

impl From<&StrategyCell> for MapCell {
    fn from(c: &StrategyCell) -> MapCell {
        MapCell {
            phase: c.phase,
            agent_at_net: c.agent_at_net,
            pressure: c.pressure,
            rally_length: c.rally_length,
            action: c.action,
            optimum: c.optimum,
            regret: c.regret,
        }
    }
}

/// Cells by (row, rally length).
fn map_cells(cells: &[MapCell]) -> BTreeMap<(usize, u16), &MapCell> {
    cells
        .iter()
        .filter_map(|c| {
            MAP_ROWS
                .iter()
                .position(|&(phase, net, pressure, _)| {
                    phase == c.phase && net == c.agent_at_net && pressure == c.pressure
                })
                .map(|row| ((row, c.rally_length), c))
        })
        .collect()
}

/// A map cell the rules can reach: the serve and the return at rally length 0 only, the baseline
/// from the first rally shot, the net from the second.
fn reachable(phase: Phase, at_net: bool, column: i32) -> bool {
    let first_column = match (phase, at_net) {
        (Phase::Rally, true) => 2,
        (Phase::Rally, false) => 1,
        _ => 0,
    };
    column >= first_column && (phase == Phase::Rally || column == 0)
}

/// A cell's colour (regret) and text (the action, and the optimum's where it differs).
fn cell_look(cell: Option<&&MapCell>) -> (RGBColor, String) {
    let Some(c) = cell else { return (UNPLAYED_CELL, "–".to_string()) };
    let fill = shade(REGRET_COLOUR, c.regret / MAP_FULL_REGRET);
    let text = if c.action == c.optimum {
        short_name(c.action).to_string()
    } else {
        format!("{} ({})", short_name(c.action), short_name(c.optimum))
    };
    (fill, text)
}

const REGRET_COLOUR: RGBColor = RGBColor(200, 40, 40);
const UNPLAYED_CELL: RGBColor = RGBColor(225, 225, 225);

fn strategy_map_figure(name: &str, result: &SkillResult) -> anyhow::Result<Figure> {
    let cells: Vec<MapCell> = result.summary.strategy.iter().map(MapCell::from).collect();
    let title = format!(
        "Strategy map of {name} at skill {:.2}: its most frequent action (top) against the optimum's (below, where they differ), coloured by regret",
        result.skill
    );
    let caption = format!(
        "{name} at skill {:.2}: most frequent action / the optimum's where it differs; colour: regret (full at {:.0} pp)",
        result.skill,
        100.0 * MAP_FULL_REGRET
    );
    map_figure("strategy_map", title, caption, &cells)
}

/// The strategy map of a policy against a playing style, exact (`standing::style_map_cells`).
pub fn style_map_figure(
    name: &str,
    style: Opponent,
    skill: f64,
    cells: &[MapCell],
) -> anyhow::Result<Figure> {
    let title = format!(
        "Strategy map of {name} against the {style} at skill {skill:.2}, exactly: its choice where the point most often reaches each cell (top) against the best response's (below, where they differ), coloured by regret"
    );
    let caption = format!(
        "{name} against the {style} at skill {skill:.2}, exact: its choice / the best response's where it differs; colour: regret (full at {:.0} pp)",
        100.0 * MAP_FULL_REGRET
    );
    map_figure("strategy_map_against_style", title, caption, cells)
}

fn map_figure(
    name: &'static str,
    title: String,
    caption: String,
    cells: &[MapCell],
) -> anyhow::Result<Figure> {
    let cells = map_cells(cells);
    let columns = i32::from(STATIONARY_RALLY) + 1;
    svg_figure(name, title, STRATEGY_MAP_SIZE, |root| {
        let mut chart = ChartBuilder::on(root)
            .caption(caption, (FONT, 15))
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(130)
            .build_cartesian_2d(
                (0..columns - 1).into_segmented(),
                (0..MAP_ROWS.len() as i32 - 1).into_segmented(),
            )?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_labels(columns as usize)
            .y_labels(MAP_ROWS.len())
            .x_desc("rally length (agent shots already played in the point; 16: 16 and longer)")
            .x_label_formatter(&|v| match v {
                SegmentValue::CenterOf(i) => i.to_string(),
                _ => String::new(),
            })
            .y_label_formatter(&|v| match v {
                SegmentValue::CenterOf(i) => {
                    MAP_ROWS.get(*i as usize).map_or("", |r| r.3).to_string()
                }
                _ => String::new(),
            })
            .draw()?;
        for (row, &(phase, at_net, _, _)) in MAP_ROWS.iter().enumerate() {
            for column in (0..columns).filter(|&c| reachable(phase, at_net, c)) {
                let (fill, text) = cell_look(cells.get(&(row, column as u16)));
                let (r, x) = (row as i32, column);
                let corners = [
                    (SegmentValue::Exact(x), SegmentValue::Exact(r)),
                    (SegmentValue::Exact(x + 1), SegmentValue::Exact(r + 1)),
                ];
                chart
                    .draw_series(std::iter::once(Rectangle::new(corners.clone(), fill.filled())))?;
                chart
                    .draw_series(std::iter::once(Rectangle::new(corners, WHITE.stroke_width(1))))?;
                chart.draw_series(std::iter::once(Text::new(
                    text,
                    (SegmentValue::CenterOf(x), SegmentValue::CenterOf(r)),
                    centred(9),
                )))?;
            }
        }
        Ok(())
    })
}

/// Every sweep figure: the strategy map of each agent at the skill nearest `map_skill` (the
/// optimum's own map if the sweep has no agent).
pub fn sweep_figures(results: &[SkillResult], map_skill: f64) -> anyhow::Result<Vec<Figure>> {
    anyhow::ensure!(!results.is_empty(), "no sweep results to draw");
    let policies = policies(results);
    let mut figures = vec![
        win_rate_figure(results, &policies)?,
        return_figure(results, &policies)?,
        serve_return_figure(results, &policies)?,
        defensive_figure(results, &policies)?,
        action_distribution_figure(&policies, map_skill)?,
        heatmap_figure(&policies)?,
    ];
    let mapped: Vec<_> =
        at_skill(&policies, map_skill).into_iter().filter(|(p, _)| !p.baseline).take(1).collect();
    let mapped = if mapped.is_empty() {
        at_skill(&policies, map_skill).into_iter().take(1).collect()
    } else {
        mapped
    };
    for (policy, result) in mapped {
        figures.push(strategy_map_figure(&policy.name, result)?);
    }
    Ok(figures)
}
