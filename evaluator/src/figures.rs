//! The paper's figures and the strategy map, drawn with plotters as SVG and rasterised to PNG with
//! resvg: from sweep results (win rate, return, serve and return point-win, defensive actions
//! against skill; action distributions; the skill-by-action heatmap; the strategy map) and from
//! training logs (several runs on one figure). The random policy and the optimum stand beside
//! every agent, and rates carry their 95% bands.

use crate::metrics::{wilson_interval, StrategyCell};
use crate::sweep::{Baseline, SkillResult};
use anyhow::Context;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use tennis_sim::decisions::STATIONARY_RALLY;
use tennis_sim::{Action, BestOf, Phase};

/// A drawn figure: its file stem, its title and its SVG document.
#[derive(Clone, Debug)]
pub struct Figure {
    pub name: &'static str,
    pub title: String,
    pub svg: String,
}

/// The fields of a `train.jsonl` line the figures use.
#[derive(Clone, Debug, Deserialize)]
pub struct TrainingPoint {
    pub r#match: u64,
    #[serde(rename = "return")]
    pub episode_return: f64,
    pub won: bool,
    pub skill: f64,
}

/// One run's training log, named for the legend.
#[derive(Clone, Debug)]
pub struct TrainingRun {
    pub name: String,
    pub points: Vec<TrainingPoint>,
    pub best_of: BestOf,
}

impl TrainingRun {
    /// Reads a `train.jsonl`; the run is named by its directory and played best of the sets its
    /// `config.json` says (three if there is none).
    pub fn read(path: &Path) -> anyhow::Result<TrainingRun> {
        let text =
            std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
        let points = read_training_log(&text).with_context(|| format!("in {}", path.display()))?;
        anyhow::ensure!(!points.is_empty(), "{} has no matches", path.display());
        let directory = path.parent().unwrap_or(Path::new("."));
        #[derive(Deserialize)]
        struct Rules {
            best_of: BestOf,
        }
        let best_of = std::fs::read_to_string(directory.join("config.json"))
            .ok()
            .and_then(|text| serde_json::from_str::<Rules>(&text).ok())
            .map_or(BestOf::Three, |rules| rules.best_of);
        let name = directory
            .file_name()
            .map_or_else(|| path.display().to_string(), |name| name.to_string_lossy().into_owned());
        Ok(TrainingRun { name, points, best_of })
    }
}

pub fn read_training_log(text: &str) -> anyhow::Result<Vec<TrainingPoint>> {
    text.lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
        .map(|(i, line)| {
            serde_json::from_str(line).map_err(|e| anyhow::anyhow!("line {}: {e}", i + 1))
        })
        .collect()
}

/// Trailing mean over up to `window` values.
pub fn rolling_mean(values: &[f64], window: usize) -> Vec<f64> {
    let mut sum = 0.0;
    values
        .iter()
        .enumerate()
        .map(|(i, &v)| {
            sum += v;
            if i >= window {
                sum -= values[i - window];
            }
            sum / (i + 1).min(window) as f64
        })
        .collect()
}

const AGENT_COLOURS: [RGBColor; 4] =
    [RGBColor(31, 78, 156), RGBColor(214, 96, 39), RGBColor(44, 141, 60), RGBColor(148, 70, 160)];
const ORACLE_COLOUR: RGBColor = RGBColor(20, 20, 20);
const RANDOM_COLOUR: RGBColor = RGBColor(150, 150, 150);
const FONT: &str = "sans-serif";
const SIZE: (u32, u32) = (900, 540);

/// The policies of a sweep in legend order (agents, then the optimum, then random), each with its
/// results by skill and its colour.
struct PolicyRows<'a> {
    name: String,
    colour: RGBColor,
    baseline: bool,
    rows: Vec<&'a SkillResult>,
}

/// A policy's name for a legend: a checkpoint `dqn:runs/<run>/checkpoints/<c>` as `<run> <c>`.
pub fn display_name(policy: &str) -> String {
    let Some(path) = policy.strip_prefix("dqn:") else { return policy.to_string() };
    let parts: Vec<&str> = path.split('/').filter(|p| !p.is_empty()).collect();
    match parts.iter().position(|&p| p == "checkpoints") {
        Some(i) if i > 0 && i + 1 < parts.len() => format!("{} {}", parts[i - 1], parts[i + 1]),
        _ => policy.to_string(),
    }
}

fn policies(results: &[SkillResult]) -> Vec<PolicyRows<'_>> {
    let mut names: Vec<&str> = Vec::new();
    for r in results {
        if !names.contains(&r.policy.as_str()) {
            names.push(&r.policy);
        }
    }
    let rank = |name: &str| match name {
        n if n == Baseline::Oracle.name() => 1,
        n if n == Baseline::Random.name() => 2,
        _ => 0,
    };
    names.sort_by_key(|n| rank(n));
    let mut agents = 0;
    names
        .into_iter()
        .map(|name| {
            let mut rows: Vec<&SkillResult> = results.iter().filter(|r| r.policy == name).collect();
            rows.sort_by(|a, b| a.skill.total_cmp(&b.skill));
            let colour = match rank(name) {
                1 => ORACLE_COLOUR,
                2 => RANDOM_COLOUR,
                _ => {
                    agents += 1;
                    AGENT_COLOURS[(agents - 1) % AGENT_COLOURS.len()]
                }
            };
            PolicyRows { name: display_name(name), colour, baseline: rank(name) > 0, rows }
        })
        .collect()
}

/// A point of a line: x, y and the band (low, high) around y, if it has one.
type BandedPoint = (f64, f64, Option<(f64, f64)>);

/// A line with an optional band.
struct Curve {
    name: String,
    colour: RGBColor,
    dashed: bool,
    points: Vec<BandedPoint>,
}

struct Axes<'a> {
    caption: &'a str,
    x_desc: &'a str,
    y_desc: &'a str,
    x: std::ops::Range<f64>,
    y: std::ops::Range<f64>,
    percent: bool,
    /// Whole numbers on the x axis (matches) rather than two decimals (skills).
    whole_x: bool,
    legend: SeriesLabelPosition,
}

impl Axes<'_> {
    /// Axes over skills with the legend at the upper right.
    fn skills<'a>(
        caption: &'a str,
        y_desc: &'a str,
        x: std::ops::Range<f64>,
        y: std::ops::Range<f64>,
        percent: bool,
    ) -> Axes<'a> {
        Axes {
            caption,
            x_desc: "opponent skill",
            y_desc,
            x,
            y,
            percent,
            whole_x: false,
            legend: SeriesLabelPosition::UpperRight,
        }
    }
}

fn draw_curves(
    area: &DrawingArea<SVGBackend<'_>, Shift>,
    axes: &Axes<'_>,
    curves: &[Curve],
) -> anyhow::Result<()> {
    let mut chart = ChartBuilder::on(area)
        .caption(axes.caption, (FONT, 18))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(56)
        .build_cartesian_2d(axes.x.clone(), axes.y.clone())?;
    let percent = |v: &f64| format!("{:.0}", 100.0 * v);
    let plain = |v: &f64| format!("{v:.2}");
    let whole = |v: &f64| format!("{v:.0}");
    chart
        .configure_mesh()
        .x_desc(axes.x_desc)
        .x_label_formatter(if axes.whole_x { &whole } else { &plain })
        .y_desc(axes.y_desc)
        .y_label_formatter(if axes.percent { &percent } else { &plain })
        .light_line_style(WHITE.mix(0.0))
        .draw()?;
    for curve in curves {
        let band: Vec<(f64, f64)> = curve
            .points
            .iter()
            .filter_map(|&(x, _, b)| b.map(|(_, hi)| (x, hi)))
            .chain(curve.points.iter().rev().filter_map(|&(x, _, b)| b.map(|(lo, _)| (x, lo))))
            .collect();
        if !band.is_empty() {
            chart.draw_series(std::iter::once(Polygon::new(band, curve.colour.mix(0.15))))?;
        }
    }
    for curve in curves {
        let line = curve.points.iter().map(|&(x, y, _)| (x, y));
        let style = curve.colour.stroke_width(2);
        let series = if curve.dashed {
            chart.draw_series(DashedLineSeries::new(line, 6, 4, style))?
        } else {
            chart.draw_series(LineSeries::new(line, style))?
        };
        let colour = curve.colour;
        series.label(curve.name.clone()).legend(move |(x, y)| {
            PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
        });
        if curve.points.len() < 40 {
            chart.draw_series(
                curve.points.iter().map(|&(x, y, _)| Circle::new((x, y), 3, curve.colour.filled())),
            )?;
        }
    }
    chart
        .configure_series_labels()
        .position(axes.legend.clone())
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.4))
        .label_font((FONT, 12))
        .draw()?;
    Ok(())
}

fn svg_figure(
    name: &'static str,
    title: String,
    size: (u32, u32),
    draw: impl FnOnce(&DrawingArea<SVGBackend<'_>, Shift>) -> anyhow::Result<()>,
) -> anyhow::Result<Figure> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        root.fill(&WHITE)?;
        draw(&root)?;
        root.present()?;
    }
    Ok(Figure { name, title, svg })
}

fn skill_range(results: &[SkillResult]) -> std::ops::Range<f64> {
    let (lo, hi) = results
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), r| (l.min(r.skill), h.max(r.skill)));
    if lo < hi {
        lo - 0.02..hi + 0.02
    } else {
        lo - 0.1..lo + 0.1
    }
}

fn value_range<'a>(values: impl Iterator<Item = &'a f64>) -> std::ops::Range<f64> {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| (l.min(v), h.max(v)));
    if !lo.is_finite() {
        return 0.0..1.0;
    }
    let pad = ((hi - lo) * 0.08).max(0.01);
    lo - pad..hi + pad
}

/// A rate against skill per policy, with its Wilson band from (successes, trials).
fn rate_curves(
    policies: &[PolicyRows<'_>],
    count: impl Fn(&SkillResult) -> (u64, u64),
    dashed: bool,
    suffix: &str,
) -> Vec<Curve> {
    policies
        .iter()
        .map(|p| Curve {
            name: format!("{}{suffix}", p.name),
            colour: p.colour,
            dashed: dashed || p.baseline,
            points: p
                .rows
                .iter()
                .map(|r| {
                    let (k, n) = count(r);
                    (r.skill, k as f64 / n.max(1) as f64, Some(wilson_interval(k, n)))
                })
                .collect(),
        })
        .collect()
}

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
        (1200, 500),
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
    svg_figure("defensive", "Defensive actions against skill".into(), (1200, 500), |root| {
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

/// Short action names for tight axes.
pub fn short_name(action: Action) -> &'static str {
    match action {
        Action::ServeFlatWide => "flat wide",
        Action::ServeFlatT => "flat T",
        Action::ServeKickBody => "kick",
        Action::ReturnAggressive => "ret aggr",
        Action::ReturnNeutral => "ret neutral",
        Action::ReturnBlock => "block",
        Action::RallyAggressive => "aggressive",
        Action::RallyNeutral => "neutral",
        Action::ApproachNet => "approach",
        Action::DefensiveLob => "lob",
    }
}

/// The result of each policy at the skill nearest `skill`.
fn at_skill<'a>(
    policies: &'a [PolicyRows<'a>],
    skill: f64,
) -> Vec<(&'a PolicyRows<'a>, &'a SkillResult)> {
    policies
        .iter()
        .filter_map(|p| {
            p.rows
                .iter()
                .min_by(|a, b| (a.skill - skill).abs().total_cmp(&(b.skill - skill).abs()))
                .map(|r| (p, *r))
        })
        .collect()
}

fn action_distribution_figure(policies: &[PolicyRows<'_>], skill: f64) -> anyhow::Result<Figure> {
    let chosen = at_skill(policies, skill);
    let shown = chosen.first().map_or(skill, |(_, r)| r.skill);
    let slots = chosen.len() as i32 + 1;
    svg_figure(
        "action_distribution",
        format!("Action distribution per phase at skill {shown:.2}"),
        (1300, 480),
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

/// White to `colour` as `t` goes from 0 to 1.
fn shade(colour: RGBColor, t: f64) -> RGBColor {
    let t = t.clamp(0.0, 1.0);
    let mix = |c: u8| (255.0 - (255.0 - f64::from(c)) * t).round() as u8;
    RGBColor(mix(colour.0), mix(colour.1), mix(colour.2))
}

fn centred(size: u32) -> TextStyle<'static> {
    TextStyle::from((FONT, size).into_font()).pos(Pos::new(HPos::Center, VPos::Center))
}

fn heatmap_figure(policies: &[PolicyRows<'_>]) -> anyhow::Result<Figure> {
    let width = 700 * policies.len().max(1) as u32;
    svg_figure("heatmap", "Action usage by skill (heatmap)".into(), (width, 560), |root| {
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
    })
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

fn strategy_map_figure(name: &str, result: &SkillResult) -> anyhow::Result<Figure> {
    let cells: BTreeMap<(usize, u16), &StrategyCell> = result
        .summary
        .strategy
        .iter()
        .filter_map(|c| {
            MAP_ROWS
                .iter()
                .position(|&(phase, net, pressure, _)| {
                    phase == c.phase && net == c.agent_at_net && pressure == c.pressure
                })
                .map(|row| ((row, c.rally_length), c))
        })
        .collect();
    let columns = i32::from(STATIONARY_RALLY) + 1;
    let title = format!(
        "Strategy map of {name} at skill {:.2}: its most frequent action (top) against the optimum's (below, where they differ), coloured by regret",
        result.skill
    );
    svg_figure("strategy_map", title.clone(), (1500, 560), |root| {
        let mut chart = ChartBuilder::on(root)
            .caption(
                format!("{name} at skill {:.2}: most frequent action / the optimum's where it differs; colour: regret (full at {:.0} pp)", result.skill, 100.0 * MAP_FULL_REGRET),
                (FONT, 15),
            )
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
            for column in 0..columns {
                let first_column = match (phase, at_net) {
                    (Phase::Rally, true) => 2,
                    (Phase::Rally, false) => 1,
                    _ => 0,
                };
                let reachable = column >= first_column && (phase == Phase::Rally || column == 0);
                if !reachable {
                    continue;
                }
                let key = (row, column as u16);
                let (fill, top, bottom) = match cells.get(&key) {
                    Some(c) => (
                        shade(RGBColor(200, 40, 40), c.regret / MAP_FULL_REGRET),
                        short_name(c.action).to_string(),
                        if c.action == c.optimum {
                            String::new()
                        } else {
                            format!("({})", short_name(c.optimum))
                        },
                    ),
                    None => (RGBColor(225, 225, 225), "–".to_string(), String::new()),
                };
                let (r, x) = (row as i32, column);
                chart.draw_series(std::iter::once(Rectangle::new(
                    [
                        (SegmentValue::Exact(x), SegmentValue::Exact(r)),
                        (SegmentValue::Exact(x + 1), SegmentValue::Exact(r + 1)),
                    ],
                    fill.filled(),
                )))?;
                chart.draw_series(std::iter::once(Rectangle::new(
                    [
                        (SegmentValue::Exact(x), SegmentValue::Exact(r)),
                        (SegmentValue::Exact(x + 1), SegmentValue::Exact(r + 1)),
                    ],
                    WHITE.stroke_width(1),
                )))?;
                let text = if bottom.is_empty() { top } else { format!("{top} {bottom}") };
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

/// The win rate of each snapshot against the matches it had trained on, one line per skill, with
/// the random policy's and the optimum's win rate at the same skills (dashed, swept the same way).
pub fn history_figure(
    history: &[(u64, &[SkillResult])],
    baselines: &[SkillResult],
) -> anyhow::Result<Figure> {
    let Some((_, first)) = history.first() else { anyhow::bail!("no snapshots to draw") };
    let last = history.iter().map(|(m, _)| *m).max().unwrap_or(1).max(1) as f64;
    let mut curves = Vec::new();
    for (i, skill) in first.iter().map(|r| r.skill).enumerate() {
        let colour = AGENT_COLOURS[i % AGENT_COLOURS.len()];
        let points = history
            .iter()
            .filter_map(|(matches, results)| {
                let r = results.iter().find(|r| r.skill == skill)?;
                Some((*matches as f64, r.summary.win_rate, Some(r.summary.win_ci95)))
            })
            .collect();
        curves.push(Curve { name: format!("agent at {skill:.2}"), colour, dashed: false, points });
        for (baseline, tint) in [(Baseline::Oracle, 0.8), (Baseline::Random, 0.35)] {
            let Some(b) =
                baselines.iter().find(|b| b.skill == skill && b.policy == baseline.name())
            else {
                continue;
            };
            let rate = b.summary.win_rate;
            curves.push(Curve {
                name: format!("{} at {skill:.2}", baseline.name()),
                colour: shade(colour, tint),
                dashed: true,
                points: vec![(0.0, rate, None), (last, rate, None)],
            });
        }
    }
    svg_figure("history", "Win rate of each snapshot during training".into(), (1000, 520), |root| {
        let axes = Axes {
            caption: "Win rate of each weight snapshot (95% band); dashed: the optimum (dark) and random (light)",
            x_desc: "training matches",
            y_desc: "match win %",
            x: 0.0..last,
            y: 0.0..1.02,
            percent: true,
            whole_x: true,
            legend: SeriesLabelPosition::LowerRight,
        };
        draw_curves(root, &axes, &curves)
    })
}

/// Training curves of several runs: rolling return above; rolling win rate below, with the
/// random policy's and the optimum's exact match-win at each match's skill (fatigue-free).
pub fn training_figure(runs: &[TrainingRun]) -> anyhow::Result<Figure> {
    anyhow::ensure!(!runs.is_empty(), "no training logs to draw");
    let series = |run: &TrainingRun, f: &dyn Fn(&TrainingPoint) -> f64, window| {
        let values: Vec<f64> = run.points.iter().map(f).collect();
        rolling_mean(&values, window)
            .into_iter()
            .zip(&run.points)
            .map(|(v, p)| (p.r#match as f64, v, None))
            .collect::<Vec<_>>()
    };
    let mut returns = Vec::new();
    let mut wins = Vec::new();
    for (i, run) in runs.iter().enumerate() {
        let colour = AGENT_COLOURS[i % AGENT_COLOURS.len()];
        let name = run.name.clone();
        returns.push(Curve {
            name: name.clone(),
            colour,
            dashed: false,
            points: series(run, &|p| p.episode_return, 25),
        });
        wins.push(Curve {
            name,
            colour,
            dashed: false,
            points: series(run, &|p| f64::from(u8::from(p.won)), 100),
        });
    }
    // The baselines' exact match-win at the skills the first run trained at.
    let first = &runs[0];
    let mut exact: BTreeMap<u64, (f64, f64)> = BTreeMap::new();
    for (baseline, colour) in [(Baseline::Oracle, ORACLE_COLOUR), (Baseline::Random, RANDOM_COLOUR)]
    {
        let points = first
            .points
            .iter()
            .map(|p| {
                let values = exact.entry(p.skill.to_bits()).or_insert_with(|| {
                    let of = |b: Baseline| b.exact(p.skill, first.best_of).scoring.match_win;
                    (of(Baseline::Oracle), of(Baseline::Random))
                });
                let value = if baseline == Baseline::Oracle { values.0 } else { values.1 };
                (p.r#match as f64, value, None)
            })
            .collect();
        wins.push(Curve {
            name: format!("{} (exact, fatigue-free)", baseline.name()),
            colour,
            dashed: true,
            points,
        });
    }
    wins.push(Curve {
        name: "opponent skill".into(),
        colour: RGBColor(192, 57, 43),
        dashed: true,
        points: first.points.iter().map(|p| (p.r#match as f64, p.skill, None)).collect(),
    });
    let last = runs.iter().flat_map(|r| r.points.last()).map(|p| p.r#match).max().unwrap_or(1);
    let x = 0.0..(last.max(1) as f64);
    let ys: Vec<f64> = returns.iter().flat_map(|c| c.points.iter().map(|p| p.1)).collect();
    let names: Vec<&str> = runs.iter().map(|r| r.name.as_str()).collect();
    svg_figure("training", format!("Training curves: {}", names.join(", ")), (1000, 760), |root| {
        let (upper, lower) = root.split_vertically(370);
        draw_curves(
            &upper,
            &Axes {
                caption: "Return per training match (mean of the last 25)",
                x_desc: "match",
                y_desc: "return",
                x: x.clone(),
                y: value_range(ys.iter()),
                percent: false,
                whole_x: true,
                legend: SeriesLabelPosition::LowerRight,
            },
            &returns,
        )?;
        draw_curves(
            &lower,
            &Axes {
                caption: "Training win rate (last 100 matches, exploring) beside the baselines' exact match-win",
                x_desc: "match",
                y_desc: "win %",
                x,
                y: 0.0..1.02,
                percent: true,
                whole_x: true,
                legend: SeriesLabelPosition::LowerRight,
            },
            &wins,
        )
    })
}

/// Turns SVG documents into PNG images with the system's fonts (loaded once).
pub struct Rasteriser {
    options: resvg::usvg::Options<'static>,
}

impl Default for Rasteriser {
    fn default() -> Rasteriser {
        Rasteriser::new()
    }
}

impl Rasteriser {
    /// Loads the system fonts; the generic sans-serif family becomes the first of DejaVu Sans,
    /// Liberation Sans, Noto Sans or any installed face. Without fonts PNGs have no text (SVGs
    /// are not affected), and a warning says so.
    pub fn new() -> Rasteriser {
        let mut options = resvg::usvg::Options::default();
        let fonts = options.fontdb_mut();
        fonts.load_system_fonts();
        let families: Vec<String> = fonts
            .faces()
            .flat_map(|face| face.families.iter().map(|(name, _)| name.clone()))
            .collect();
        let preferred = ["DejaVu Sans", "Liberation Sans", "Noto Sans"]
            .iter()
            .map(|s| s.to_string())
            .find(|name| families.contains(name))
            .or_else(|| families.first().cloned());
        match preferred {
            Some(family) => fonts.set_sans_serif_family(family),
            None => tracing::warn!("no system fonts: PNG figures will have no text"),
        }
        Rasteriser { options }
    }

    pub fn png(&self, svg: &str) -> anyhow::Result<Vec<u8>> {
        let tree = resvg::usvg::Tree::from_str(svg, &self.options)?;
        let size = tree.size().to_int_size();
        let mut pixmap = resvg::tiny_skia::Pixmap::new(size.width(), size.height())
            .context("an empty figure")?;
        resvg::render(&tree, resvg::tiny_skia::Transform::default(), &mut pixmap.as_mut());
        Ok(pixmap.encode_png()?)
    }
}

/// Writes each figure as `<name>.svg` and `<name>.png` into `directory`; returns the paths.
pub fn write_figures(figures: &[Figure], directory: &Path) -> anyhow::Result<Vec<PathBuf>> {
    std::fs::create_dir_all(directory)
        .with_context(|| format!("creating {}", directory.display()))?;
    let rasteriser = Rasteriser::new();
    let mut paths = Vec::new();
    for figure in figures {
        let svg = directory.join(format!("{}.svg", figure.name));
        std::fs::write(&svg, &figure.svg)?;
        let png = directory.join(format!("{}.png", figure.name));
        std::fs::write(&png, rasteriser.png(&figure.svg)?)?;
        paths.extend([svg, png]);
    }
    Ok(paths)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rolling_mean_over_a_trailing_window() {
        assert_eq!(rolling_mean(&[1.0, 2.0, 3.0, 4.0], 2), vec![1.0, 1.5, 2.5, 3.5]);
        assert_eq!(rolling_mean(&[], 3), Vec::<f64>::new());
    }

    #[test]
    fn training_logs_are_read_with_line_numbers_in_errors() {
        let log = "{\"match\":0,\"return\":1.5,\"won\":true,\"skill\":0.4,\"epsilon\":1}\n\n";
        assert_eq!(read_training_log(log).unwrap().len(), 1);
        let error = read_training_log("{\"match\": 1}").unwrap_err().to_string();
        assert!(error.starts_with("line 1:"), "{error}");
    }
}
