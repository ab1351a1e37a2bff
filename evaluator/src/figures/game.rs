//! The game's optimum (fatigue on) beside the point optimum: both players' fatigue through a
//! match under each (`tennis-solve sample`'s records), the optimum's shot by both fatigues at
//! the serve, the return and the first rally shot, and how its first rally shot moves with the
//! point's stake over every score (its player, from the per-user cache).

use super::kit::*;
use super::Figure;
use plotters::coord::types::RangedCoordi32;
use plotters::prelude::*;
use tennis_sim::Player;
use tennis_sim::{Action, ACTION_COUNT};
use tennis_solve::score_chain::ScoreChain;
use tennis_solve::{OptimumPolicy, PointModel, PointObjective, Sampled};

/// The points of a match the fatigue figure shows (both players near their ceiling after).
const PROFILE_POINTS: usize = 40;
const GAME_SIZE: (u32, u32) = (1200, 820);

/// Both players' mean fatigue at each point's start under each policy, a panel per record.
pub fn fatigue_figure(samples: &[Sampled]) -> anyhow::Result<Figure> {
    anyhow::ensure!(!samples.is_empty(), "no sampled records to draw");
    anyhow::ensure!(samples.len() <= 4, "at most four sampled records on one figure");
    let title = "Fatigue through a match: the game's optimum against the point optimum".to_string();
    svg_figure("fatigue_through_match", title, GAME_SIZE, |root| {
        for (panel, sample) in root.split_evenly((2, 2)).iter().zip(samples) {
            let curve =
                |name: &str, colour, dashed, profile: &[(f64, f64, u64)], agent: bool| Curve {
                    name: name.to_string(),
                    colour,
                    dashed,
                    points: (profile.iter().take(PROFILE_POINTS).enumerate())
                        .map(|(i, &(a, o, _))| (i as f64, if agent { a } else { o }, None))
                        .collect(),
                };
            let (optimum, point) = (&sample.paired.optimum, &sample.paired.point_optimum);
            let curves = [
                curve(
                    "agent, the game's optimum",
                    GAME_OPTIMUM_COLOUR,
                    false,
                    &optimum.fatigue_profile,
                    true,
                ),
                curve(
                    "opponent against it (dashed)",
                    GAME_OPTIMUM_COLOUR,
                    true,
                    &optimum.fatigue_profile,
                    false,
                ),
                curve(
                    "agent, the point optimum",
                    POINT_OPTIMUM_COLOUR,
                    false,
                    &point.fatigue_profile,
                    true,
                ),
                curve(
                    "opponent against it (dashed)",
                    POINT_OPTIMUM_COLOUR,
                    true,
                    &point.fatigue_profile,
                    false,
                ),
            ];
            let caption = format!(
                "skill {:.2}, best of {}: won {:.2}% against {:.2}% ({} matches each)",
                sample.skill,
                sample.best_of.sets_to_win() * 2 - 1,
                100.0 * optimum.rate,
                100.0 * point.rate,
                sample.paired.matches
            );
            let axes = Axes::matches(
                (&caption, "point of the match", "fatigue at the point's start"),
                0.0..(PROFILE_POINTS - 1) as f64,
                0.0..1.0,
                false,
                SeriesLabelPosition::LowerRight,
            );
            draw_curves(panel, &axes, &curves)?;
        }
        Ok(())
    })
}

/// A colour per action on the map.
const ACTION_COLOURS: [RGBColor; ACTION_COUNT] = [
    RGBColor(31, 78, 156),
    RGBColor(107, 174, 214),
    RGBColor(158, 202, 225),
    RGBColor(214, 96, 39),
    RGBColor(253, 174, 107),
    RGBColor(253, 208, 162),
    RGBColor(165, 15, 21),
    RGBColor(199, 233, 192),
    RGBColor(44, 141, 60),
    RGBColor(148, 70, 160),
];

/// The fatigues the map's cells stand for: 0, 0.05, ..., 1.
const MAP_STEPS: i32 = 20;

/// The optimum's shot by the agent's fatigue (rows) and the opponent's at the point's start
/// (columns): at the serve and the first rally shot of the match's first point, and at the return
/// of the second game's first point.
pub fn pacing_map_figure(player: &OptimumPolicy) -> anyhow::Result<Figure> {
    let chain = ScoreChain::new(player.best_of());
    let first = chain.score(0).clone();
    let second_game = chain.score(chain.after_points_won(4)).clone();
    let panels = [
        ("the serve (0-0)", &first, 0u16),
        ("the return (first point of the second game)", &second_game, 0),
        ("the first rally shot (0-0, serving)", &first, 1),
    ];
    let title = format!(
        "The game's optimum's shot by both fatigues at skill {:.2}, best of {}",
        player.skill(),
        player.best_of().sets_to_win() * 2 - 1
    );
    svg_figure("pacing_map", title, (1500, 560), |root| {
        for (area, (caption, score, rally)) in root.split_evenly((1, 3)).iter().zip(panels) {
            let mut chart = ChartBuilder::on(area)
                .caption(caption, (FONT, 16))
                .margin(10)
                .x_label_area_size(40)
                .y_label_area_size(50)
                .build_cartesian_2d(0..MAP_STEPS + 1, 0..MAP_STEPS + 1)?;
            let label = |v: &i32| format!("{:.2}", f64::from(*v) / f64::from(MAP_STEPS));
            chart
                .configure_mesh()
                .disable_mesh()
                .x_desc("opponent's fatigue at the point's start")
                .y_desc("agent's fatigue")
                .x_label_formatter(&label)
                .y_label_formatter(&label)
                .x_labels(5)
                .y_labels(5)
                .draw()?;
            let cells =
                (0..=MAP_STEPS).flat_map(|row| (0..=MAP_STEPS).map(move |column| (row, column)));
            let mut seen = [false; ACTION_COUNT];
            for (row, column) in cells {
                let fatigue = |v: i32| f64::from(v) / f64::from(MAP_STEPS);
                let Some(action) =
                    player.action_at_start(score, rally, false, fatigue(row), fatigue(column))
                else {
                    continue;
                };
                seen[action.id()] = true;
                let corners = [(column, row), (column + 1, row + 1)];
                chart.draw_series(std::iter::once(Rectangle::new(
                    corners,
                    ACTION_COLOURS[action.id()].filled(),
                )))?;
            }
            draw_action_legend(&mut chart, &seen)?;
        }
        Ok(())
    })
}

/// The legend of the actions a map panel shows.
fn draw_action_legend<'a>(
    chart: &mut ChartContext<'a, SVGBackend<'a>, Cartesian2d<RangedCoordi32, RangedCoordi32>>,
    seen: &[bool; ACTION_COUNT],
) -> anyhow::Result<()> {
    for action in Action::ALL.iter().filter(|a| seen[a.id()]) {
        let colour = ACTION_COLOURS[action.id()];
        chart
            .draw_series(std::iter::empty::<Circle<(i32, i32), i32>>())?
            .label(short_name(*action))
            .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 12, y + 5)], colour.filled()));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.4))
        .label_font((FONT, 12))
        .draw()?;
    Ok(())
}

/// A score's first rally shot over the fatigue plane: its stake (points of match-win) and the
/// share of the map's cells any point reaches where the optimum plays each rally shot.
#[derive(Clone, Copy, Debug)]
pub struct RallyByScore {
    pub stake: f64,
    pub agent_serving: bool,
    pub tiebreak: bool,
    /// Indexed by `Action::id`, shares of the reached cells (rally shots only).
    pub shares: [f64; ACTION_COUNT],
}

/// For every score in play: the stake of its point (the fatigue-free scoring chain with the point
/// optimum's point odds: the match-win after the point won less after it lost) and the game's
/// optimum's first rally shot over the map's fatigue cells (0, 0.05, ..., 1 both ways; the
/// opponent's at the point's start, the agent's at the shot).
pub fn rally_by_score(player: &OptimumPolicy) -> Vec<RallyByScore> {
    let chain = ScoreChain::new(player.best_of());
    let points =
        PointModel::solve(player.skill(), PointObjective::WinMaximising).point_win_probabilities();
    let stakes = chain.stakes(&chain.match_wins(&chain.point_wins(&points)));
    let fatigue = |v: i32| f64::from(v) / f64::from(MAP_STEPS);
    (chain.playing().into_iter())
        .map(|i| {
            let score = chain.score(i);
            let mut counts = [0usize; ACTION_COUNT];
            for (row, column) in
                (0..=MAP_STEPS).flat_map(|row| (0..=MAP_STEPS).map(move |column| (row, column)))
            {
                if let Some(action) =
                    player.action_at_start(score, 1, false, fatigue(row), fatigue(column))
                {
                    counts[action.id()] += 1;
                }
            }
            let reached = counts.iter().sum::<usize>().max(1) as f64;
            RallyByScore {
                stake: stakes[i],
                agent_serving: score.server() == Player::Agent,
                tiebreak: score.in_tiebreak(),
                shares: counts.map(|c| c as f64 / reached),
            }
        })
        .collect()
}

/// The game's optimum's first rally shot against the point's stake, a dot per score: the share
/// of the fatigue plane where it approaches, plays neutral and lobs, on the agent's serve and on
/// its return.
pub fn pacing_by_score_figure(player: &OptimumPolicy) -> anyhow::Result<Figure> {
    let scores = rally_by_score(player);
    let widest = scores.iter().map(|s| s.stake).fold(0.0, f64::max);
    let title = format!(
        "The game's optimum's first rally shot by the point's stake, every score, skill {:.2}, best of {}",
        player.skill(),
        player.best_of().sets_to_win() * 2 - 1
    );
    let shown = [
        (Action::ApproachNet, "approach", ACTION_COLOURS[Action::ApproachNet.id()]),
        (Action::RallyNeutral, "neutral", RGBColor(120, 120, 120)),
        (Action::DefensiveLob, "lob", ACTION_COLOURS[Action::DefensiveLob.id()]),
    ];
    svg_figure("pacing_by_score", title, (1400, 560), |root| {
        for (area, serving) in root.split_evenly((1, 2)).iter().zip([true, false]) {
            let caption = if serving { "the agent serving" } else { "the agent returning" };
            let mut chart = ChartBuilder::on(area)
                .caption(caption, (FONT, 16))
                .margin(12)
                .x_label_area_size(40)
                .y_label_area_size(56)
                .build_cartesian_2d(0.0..100.0 * widest * 1.05, 0.0..100.0)?;
            chart
                .configure_mesh()
                .light_line_style(WHITE.mix(0.0))
                .x_desc("the point's stake (points of match-win, won less lost)")
                .y_desc("share of the fatigue plane (%)")
                .draw()?;
            for (action, name, colour) in shown {
                let dots = (scores.iter().filter(|s| s.agent_serving == serving)).map(|s| {
                    let centre = (100.0 * s.stake, 100.0 * s.shares[action.id()]);
                    let style = if s.tiebreak { colour.stroke_width(1) } else { colour.filled() };
                    Circle::new(centre, 2, style)
                });
                chart
                    .draw_series(dots)?
                    .label(format!("{name} (rings: tiebreak points)"))
                    .legend(move |(x, y)| Circle::new((x + 6, y), 4, colour.filled()));
            }
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperRight)
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK.mix(0.4))
                .label_font((FONT, 13))
                .draw()?;
        }
        Ok(())
    })
}
