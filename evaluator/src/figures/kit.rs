//! The plotting kit every figure is drawn with: colours, fonts and the default canvas, the
//! policies of a sweep in legend order, curves with 95% bands on labelled axes, ranges, and an SVG
//! document around a drawing.

use super::Figure;
use crate::metrics::wilson_interval;
use crate::sweep::{Baseline, SkillResult};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use tennis_sim::Action;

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

pub(crate) const AGENT_COLOURS: [RGBColor; 4] =
    [RGBColor(31, 78, 156), RGBColor(214, 96, 39), RGBColor(44, 141, 60), RGBColor(148, 70, 160)];
pub(crate) const POINT_OPTIMUM_COLOUR: RGBColor = RGBColor(20, 20, 20);
/// The game's optimum (fatigue on), beside the point optimum's black.
pub(crate) const GAME_OPTIMUM_COLOUR: RGBColor = RGBColor(0, 128, 128);
pub(crate) const RANDOM_COLOUR: RGBColor = RGBColor(150, 150, 150);
/// The opponent's skill, where a figure shows it.
pub(crate) const SKILL_COLOUR: RGBColor = RGBColor(192, 57, 43);
pub(crate) const FONT: &str = "sans-serif";
pub(crate) const SIZE: (u32, u32) = (900, 540);

/// The policies of a sweep in legend order (agents, then the optimum, then random), each with its
/// results by skill and its colour.
pub(crate) struct PolicyRows<'a> {
    pub(crate) name: String,
    pub(crate) colour: RGBColor,
    pub(crate) baseline: bool,
    pub(crate) rows: Vec<&'a SkillResult>,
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

pub(crate) fn policies(results: &[SkillResult]) -> Vec<PolicyRows<'_>> {
    let mut names: Vec<&str> = Vec::new();
    for r in results {
        if !names.contains(&r.policy.as_str()) {
            names.push(&r.policy);
        }
    }
    let rank = |name: &str| match name {
        n if Baseline::PointOptimum.names(n) => 1,
        n if Baseline::Random.names(n) => 2,
        n if Baseline::Optimum.names(n) => 3,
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
                1 => POINT_OPTIMUM_COLOUR,
                2 => RANDOM_COLOUR,
                3 => GAME_OPTIMUM_COLOUR,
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
#[derive(Clone)]
pub(crate) struct Curve {
    pub(crate) name: String,
    pub(crate) colour: RGBColor,
    pub(crate) dashed: bool,
    pub(crate) points: Vec<BandedPoint>,
}

pub(crate) struct Axes<'a> {
    pub(crate) caption: &'a str,
    pub(crate) x_desc: &'a str,
    pub(crate) y_desc: &'a str,
    pub(crate) x: std::ops::Range<f64>,
    pub(crate) y: std::ops::Range<f64>,
    pub(crate) percent: bool,
    /// Whole numbers on the x axis (matches) rather than two decimals (skills).
    pub(crate) whole_x: bool,
    pub(crate) legend: SeriesLabelPosition,
}

impl Axes<'_> {
    /// Axes over training matches (`x_desc` names them), whole numbers on x.
    pub(crate) fn matches<'a>(
        (caption, x_desc, y_desc): (&'a str, &'a str, &'a str),
        x: std::ops::Range<f64>,
        y: std::ops::Range<f64>,
        percent: bool,
        legend: SeriesLabelPosition,
    ) -> Axes<'a> {
        Axes { caption, x_desc, y_desc, x, y, percent, whole_x: true, legend }
    }

    /// Axes over skills with the legend at the upper right.
    pub(crate) fn skills<'a>(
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

pub(crate) fn draw_curves(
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

pub(crate) fn svg_figure(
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

pub(crate) fn skill_range(results: &[SkillResult]) -> std::ops::Range<f64> {
    let (lo, hi) = results
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), r| (l.min(r.skill), h.max(r.skill)));
    if lo < hi {
        lo - 0.02..hi + 0.02
    } else {
        lo - 0.1..lo + 0.1
    }
}

pub(crate) fn value_range<'a>(values: impl Iterator<Item = &'a f64>) -> std::ops::Range<f64> {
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
pub(crate) fn rate_curves(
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
pub(crate) fn at_skill<'a>(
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

/// White to `colour` as `t` goes from 0 to 1.
pub(crate) fn shade(colour: RGBColor, t: f64) -> RGBColor {
    let t = t.clamp(0.0, 1.0);
    let mix = |c: u8| (255.0 - (255.0 - f64::from(c)) * t).round() as u8;
    RGBColor(mix(colour.0), mix(colour.1), mix(colour.2))
}

pub(crate) fn centred(size: u32) -> TextStyle<'static> {
    TextStyle::from((FONT, size).into_font()).pos(Pos::new(HPos::Center, VPos::Center))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rolling_mean_over_a_trailing_window() {
        assert_eq!(rolling_mean(&[1.0, 2.0, 3.0, 4.0], 2), vec![1.0, 1.5, 2.5, 3.5]);
        assert_eq!(rolling_mean(&[], 3), Vec::<f64>::new());
    }
}
