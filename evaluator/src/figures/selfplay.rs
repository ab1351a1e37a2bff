//! Self-play's clock: each run's exact exploitability snapshot by snapshot (from its
//! `eval.jsonl`), as a share of random play's, beside random play (100%) and the equilibrium (0):
//! left the whole range, right the curves close up with the self-play protocol's lines (3% and
//! 5% of random play's, docs/results/selfplay.md).

use super::kit::*;
use super::runs::run_best_of;
use super::Figure;
use crate::eval_log::read_eval_log;
use plotters::prelude::*;
use std::path::Path;
use tennis_runlog::RunDirectory;
use tennis_sim::BestOf;
use tennis_solve::point_game::{uniform_side, Standing};

/// One run's exploitability over training, at one skill.
#[derive(Clone, Debug)]
pub struct ExploitabilityCurve {
    pub name: String,
    pub skill: f64,
    pub best_of: BestOf,
    /// (matches trained, exploitability in match-win) of each evaluated snapshot.
    pub points: Vec<(u64, f64)>,
}

impl ExploitabilityCurve {
    /// A run's curve at the first skill its watcher gave a standing at; fails on a run without
    /// standings (one that did not play against playing opponents).
    pub fn read(run: &Path) -> anyhow::Result<ExploitabilityCurve> {
        let run = RunDirectory::new(run);
        let history = read_eval_log(&run.eval_log())?;
        let Some(skill) = history.iter().find_map(|s| s.standings.first()).map(|s| s.skill) else {
            anyhow::bail!(
                "{} has no exact standings (not a run against playing opponents)",
                run.name()
            )
        };
        let points = (history.iter())
            .filter_map(|s| {
                let standing = s.standings.iter().find(|t| t.skill == skill)?;
                Some((s.matches_trained, standing.exploitability))
            })
            .collect();
        Ok(ExploitabilityCurve { name: run.name(), skill, best_of: run_best_of(&run), points })
    }
}

/// The protocol's lines, as shares of random play's exploitability.
const TARGET_LINES: [(f64, &str); 2] = [(0.03, "3% (final target)"), (0.05, "5% (last third)")];

/// Two colours after the agents' four, for up to six runs (then repeated).
const MORE_RUN_COLOURS: [RGBColor; 2] = [RGBColor(180, 30, 60), RGBColor(20, 150, 170)];

fn run_colour(i: usize) -> RGBColor {
    let i = i % (AGENT_COLOURS.len() + MORE_RUN_COLOURS.len());
    AGENT_COLOURS.get(i).copied().unwrap_or_else(|| MORE_RUN_COLOURS[i - AGENT_COLOURS.len()])
}

/// The runs' exploitability over training; every run must be at the same skill and length of match.
pub fn exploitability_figure(runs: &[ExploitabilityCurve]) -> anyhow::Result<Figure> {
    let Some(first) = runs.first() else { anyhow::bail!("no runs to draw") };
    if let Some(other) = runs.iter().find(|r| r.skill != first.skill || r.best_of != first.best_of)
    {
        anyhow::bail!(
            "{} is at skill {} best of {:?}, {} at {} best of {:?}: draw one game at a time",
            other.name,
            other.skill,
            other.best_of,
            first.name,
            first.skill,
            first.best_of
        );
    }
    let random = Standing::of(&uniform_side, first.skill, first.best_of).exploitability;
    let last = runs.iter().flat_map(|r| r.points.iter().map(|p| p.0)).max().unwrap_or(1).max(1);
    let flat = |value: f64| vec![(0.0, value, None), (last as f64, value, None)];
    let mut curves: Vec<Curve> = (runs.iter().enumerate())
        .map(|(i, run)| Curve {
            name: run.name.clone(),
            colour: run_colour(i),
            dashed: false,
            points: run.points.iter().map(|&(m, e)| (m as f64, e / random, None)).collect(),
        })
        .collect();
    let top = curves.iter().flat_map(|c| c.points.iter().map(|p| p.1)).fold(0.06, f64::max);
    let references = [
        (format!("random play ({:.2} points)", 100.0 * random), 1.0, RANDOM_COLOUR),
        ("the equilibrium (0)".to_string(), 0.0, POINT_OPTIMUM_COLOUR),
    ];
    let mut whole = Vec::new();
    for (name, value, colour) in references {
        whole.push(Curve { name, colour, dashed: true, points: flat(value) });
    }
    let mut close = Vec::new();
    for (value, name) in TARGET_LINES {
        close.push(Curve {
            name: name.into(),
            colour: RANDOM_COLOUR,
            dashed: true,
            points: flat(value),
        });
    }
    let title = format!(
        "Exact exploitability over training at skill {:.2}, as a share of random play's",
        first.skill
    );
    svg_figure("exploitability", title, (1200, 520), |root| {
        let (left, right) = root.split_horizontally(560);
        let axes = |caption, y, legend| {
            Axes::matches(
                (caption, "training matches", "% of random play's"),
                0.0..last as f64,
                y,
                true,
                legend,
            )
        };
        let mut all = curves.clone();
        all.extend(whole);
        let caption = "The whole range (dashed: random play, the equilibrium)";
        draw_curves(&left, &axes(caption, -0.02..1.05, SeriesLabelPosition::MiddleRight), &all)?;
        curves.extend(close);
        let caption = "Close up (dashed: the protocol's lines)";
        draw_curves(
            &right,
            &axes(caption, 0.0..top * 1.1, SeriesLabelPosition::UpperRight),
            &curves,
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn curve(name: &str, skill: f64) -> ExploitabilityCurve {
        let points = vec![(1000, 0.0115), (2000, 0.0005), (3000, 0.0005)];
        ExploitabilityCurve { name: name.into(), skill, best_of: BestOf::Three, points }
    }

    #[test]
    fn each_run_is_drawn_beside_random_play_the_equilibrium_and_the_protocols_lines() {
        let figure = exploitability_figure(&[curve("seed-1", 0.5), curve("seed-2", 0.5)]).unwrap();
        for name in [
            "seed-1",
            "seed-2",
            "random play (15.40 points)",
            "the equilibrium (0)",
            "3% (final target)",
        ] {
            assert!(figure.svg.contains(name), "{name} missing");
        }
    }

    #[test]
    fn runs_of_different_games_or_none_are_refused() {
        let error = exploitability_figure(&[curve("a", 0.5), curve("b", 0.7)]).unwrap_err();
        assert!(error.to_string().contains("one game at a time"), "{error}");
        assert!(exploitability_figure(&[]).is_err());
    }
}
