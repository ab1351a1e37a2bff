//! The paper's figures and the strategy map, drawn with plotters as SVG and rasterised to PNG with
//! resvg. The random policy and the optimum stand beside every agent, and rates carry their 95%
//! bands.
//!
//! - `runs`: reading training logs for the figures;
//! - `kit`: the plotting kit (colours, canvas, curves on axes, the policies of a sweep and their
//!   names in legends);
//! - `sweep`: the figures of a sweep (against skill, by phase and action, the strategy map);
//! - `training`: the snapshot history and the training curves;
//! - `selfplay`: self-play runs' exact exploitability over training;
//! - `game`: the game's optimum (fatigue on) beside the point optimum: fatigue through a match,
//!   its shot by both fatigues, and its first rally shot by the point's stake;
//! - `raster`: PNG images and writing figures to a directory.

mod game;
mod kit;
mod raster;
mod runs;
mod selfplay;
mod sweep;
mod training;

pub use game::{
    fatigue_figure, pacing_by_score_figure, pacing_map_figure, rally_by_score, RallyByScore,
};
pub use kit::{display_name, rolling_mean, short_name};
pub use raster::{write_figures, Rasteriser};
pub use runs::TrainingRun;
pub use selfplay::{exploitability_figure, ExploitabilityCurve};
pub use sweep::{style_map_figure, sweep_figures, MapCell};
pub use training::{history_figure, standings_figure, training_figure};

/// A drawn figure: its file stem, its title and its SVG document.
#[derive(Clone, Debug)]
pub struct Figure {
    pub name: &'static str,
    pub title: String,
    pub svg: String,
}
