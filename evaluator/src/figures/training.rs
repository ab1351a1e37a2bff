//! The figures of training: the win rate of each evaluated snapshot, the training curves of one
//! or several runs beside the baselines' exact match-win, and a run's exact standings against
//! playing opponents snapshot by snapshot.

use super::kit::*;
use super::runs::TrainingRun;
use super::Figure;
use crate::sweep::{Baseline, SkillResult};
use plotters::prelude::*;
use std::collections::BTreeMap;
use tennis_runlog::MatchRecord;
use tennis_sim::{BestOf, Opponent};
use tennis_solve::point_game::{style_side, uniform_side, Side, Standing};
use tennis_solve::PointGame;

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
        for (baseline, tint) in [(Baseline::PointOptimum, 0.8), (Baseline::Random, 0.35)] {
            let Some(b) = baselines.iter().find(|b| b.skill == skill && baseline.names(&b.policy))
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
    svg_figure(
        "history",
        "Win rate of each snapshot during training".into(),
        HISTORY_SIZE,
        |root| {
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
        },
    )
}

/// The canvas of the history figure.
const HISTORY_SIZE: (u32, u32) = (1000, 520);
/// The canvas of the training figure, and the height of its upper panel.
const TRAINING_SIZE: (u32, u32) = (1000, 760);
const TRAINING_UPPER_PANEL: u32 = 370;
/// Matches in the rolling means of the training curves: returns, and win rates.
const RETURN_WINDOW: usize = 25;
const WIN_RATE_WINDOW: usize = 100;

/// A rolling mean of one field of a run's records, against the match.
fn rolling_series(run: &TrainingRun, field: fn(&MatchRecord) -> f64, window: usize) -> Points {
    let values: Vec<f64> = run.records.iter().map(field).collect();
    rolling_mean(&values, window)
        .into_iter()
        .zip(&run.records)
        .map(|(v, record)| (record.r#match as f64, v, None))
        .collect()
}

type Points = Vec<(f64, f64, Option<(f64, f64)>)>;

/// The optimum's and the random policy's exact match-win at the skill of each match `run`
/// trained at (fatigue-free), dashed, and the skill itself.
fn baseline_curves(run: &TrainingRun) -> Vec<Curve> {
    let mut exact: BTreeMap<u64, (f64, f64)> = BTreeMap::new();
    let mut of = |skill: f64| {
        *exact.entry(skill.to_bits()).or_insert_with(|| {
            let at = |b: Baseline| {
                b.exact(skill, run.best_of).expect("a point-model baseline").scoring.match_win
            };
            (at(Baseline::PointOptimum), at(Baseline::Random))
        })
    };
    let values: Vec<(f64, (f64, f64))> =
        run.records.iter().map(|r| (r.r#match as f64, of(r.skill))).collect();
    let curve = |baseline: Baseline, colour, pick: fn((f64, f64)) -> f64| Curve {
        name: format!("{} (exact, fatigue-free)", baseline.name()),
        colour,
        dashed: true,
        points: values.iter().map(|&(m, v)| (m, pick(v), None)).collect(),
    };
    vec![
        curve(Baseline::PointOptimum, POINT_OPTIMUM_COLOUR, |v| v.0),
        curve(Baseline::Random, RANDOM_COLOUR, |v| v.1),
        Curve {
            name: "opponent skill".into(),
            colour: SKILL_COLOUR,
            dashed: true,
            points: run.records.iter().map(|r| (r.r#match as f64, r.skill, None)).collect(),
        },
    ]
}

/// Training curves of several runs: rolling return above; rolling win rate below, with the
/// random policy's and the optimum's exact match-win at each match's skill (fatigue-free).
pub fn training_figure(runs: &[TrainingRun]) -> anyhow::Result<Figure> {
    anyhow::ensure!(!runs.is_empty(), "no training logs to draw");
    let curve = |i: usize, run: &TrainingRun, points| Curve {
        name: run.name.clone(),
        colour: AGENT_COLOURS[i % AGENT_COLOURS.len()],
        dashed: false,
        points,
    };
    let returns: Vec<Curve> = (runs.iter().enumerate())
        .map(|(i, run)| curve(i, run, rolling_series(run, |r| r.episode_return, RETURN_WINDOW)))
        .collect();
    let won = |r: &MatchRecord| f64::from(u8::from(r.won));
    let mut wins: Vec<Curve> = (runs.iter().enumerate())
        .map(|(i, run)| curve(i, run, rolling_series(run, won, WIN_RATE_WINDOW)))
        .collect();
    wins.extend(baseline_curves(&runs[0]));
    let last = runs.iter().flat_map(|r| r.records.last()).map(|r| r.r#match).max().unwrap_or(1);
    let x = 0.0..(last.max(1) as f64);
    let ys: Vec<f64> = returns.iter().flat_map(|c| c.points.iter().map(|p| p.1)).collect();
    let names: Vec<&str> = runs.iter().map(|r| r.name.as_str()).collect();
    let title = format!("Training curves: {}", names.join(", "));
    svg_figure("training", title, TRAINING_SIZE, |root| {
        let (upper, lower) = root.split_vertically(TRAINING_UPPER_PANEL);
        let axes = |caption, y_desc, y, percent| {
            let legend = SeriesLabelPosition::LowerRight;
            Axes::matches((caption, "match", y_desc), x.clone(), y, percent, legend)
        };
        let return_caption =
            format!("Return per training match (mean of the last {RETURN_WINDOW})");
        let return_axes = axes(&return_caption, "return", value_range(ys.iter()), false);
        draw_curves(&upper, &return_axes, &returns)?;
        let win_caption = format!(
            "Training win rate (last {WIN_RATE_WINDOW} matches, exploring) beside the baselines' exact match-win"
        );
        draw_curves(&lower, &axes(&win_caption, "win %", 0.0..1.02, true), &wins)
    })
}

/// The canvas of the standings figure, and the width of its left panel.
const STANDINGS_SIZE: (u32, u32) = (1200, 520);
const STANDINGS_LEFT_PANEL: u32 = 560;

/// A run against playing opponents, snapshot by snapshot, exactly (fatigue off): left, each
/// skill's exploitability (what the best response against the snapshot gains over the
/// equilibrium's value) beside random play's (dashed); right, the match-win against each style at
/// the first skill beside the best response to that style (dashed).
pub fn standings_figure(history: &[(u64, &[Standing])], best_of: BestOf) -> anyhow::Result<Figure> {
    let Some((_, first)) = history.iter().find(|(_, s)| !s.is_empty()) else {
        anyhow::bail!("no standings to draw")
    };
    let last = history.iter().map(|(m, _)| *m).max().unwrap_or(1).max(1) as f64;
    let flat = |value: f64| vec![(0.0, value, None), (last, value, None)];
    let mut exploitability = Vec::new();
    for (i, skill) in first.iter().map(|s| s.skill).enumerate() {
        let colour = AGENT_COLOURS[i % AGENT_COLOURS.len()];
        let points = (history.iter())
            .filter_map(|(m, standings)| {
                let s = standings.iter().find(|s| s.skill == skill)?;
                Some((*m as f64, s.exploitability, None))
            })
            .collect();
        exploitability.push(Curve {
            name: format!("agent at {skill:.2}"),
            colour,
            dashed: false,
            points,
        });
        let random = Standing::of(&uniform_side, skill, best_of).exploitability;
        exploitability.push(Curve {
            name: format!("random at {skill:.2}"),
            colour: shade(colour, 0.35),
            dashed: true,
            points: flat(random),
        });
    }
    let skill = first[0].skill;
    let mut styles = Vec::new();
    for (i, style) in Opponent::STYLES.into_iter().enumerate() {
        let colour = AGENT_COLOURS[i % AGENT_COLOURS.len()];
        let points = (history.iter())
            .filter_map(|(m, standings)| {
                let s = standings.iter().find(|s| s.skill == skill)?;
                Some((*m as f64, *s.against_styles.get(style.name())?, None))
            })
            .collect();
        styles.push(Curve { name: format!("against {style}"), colour, dashed: false, points });
        let side = style_side(style);
        let best = PointGame::solve(skill, Side::Optimise, Side::Fixed(&side)).match_win(best_of);
        styles.push(Curve {
            name: format!("best response to {style}"),
            colour: shade(colour, 0.6),
            dashed: true,
            points: flat(best),
        });
    }
    let ys: Vec<f64> = exploitability.iter().flat_map(|c| c.points.iter().map(|p| p.1)).collect();
    let top = ys.iter().copied().fold(0.0, f64::max) * 1.08 + 0.005;
    let win_ys: Vec<f64> = styles.iter().flat_map(|c| c.points.iter().map(|p| p.1)).collect();
    let title = "Exact standing of each snapshot against playing opponents".to_string();
    svg_figure("standings", title, STANDINGS_SIZE, |root| {
        let (left, right) = root.split_horizontally(STANDINGS_LEFT_PANEL);
        let axes = |caption, y_desc, y, legend| {
            Axes::matches((caption, "training matches", y_desc), 0.0..last, y, true, legend)
        };
        let left_axes = axes(
            "Exploitability (dashed: random play)",
            "match-win points given up",
            0.0..top,
            SeriesLabelPosition::UpperRight,
        );
        draw_curves(&left, &left_axes, &exploitability)?;
        let caption = format!("Match-win at skill {skill:.2} (dashed: each style's best response)");
        let (y, legend) = (value_range(win_ys.iter()), SeriesLabelPosition::LowerLeft);
        draw_curves(&right, &axes(&caption, "match win %", y, legend), &styles)
    })
}
