//! The binary's subcommands, one module each: its arguments and its run. `judge` lives in the
//! library (`tennis_evaluator::judge`), whose tests use it; what several share is here.

pub mod data_bound;
pub mod demo;
pub mod figures;
pub mod predict;
pub mod report;
pub mod standing;
pub mod sweep;
pub mod watch;

use tennis_evaluator::sweep::GameReading;
use tennis_process::{exit_bad_input, parse_skill};
use tennis_sim::Opponent;

/// The skills a watched run is swept at: the curriculum's last phase and beyond, where policies
/// differ.
const WATCH_SKILLS: [f64; 4] = [0.50, 0.70, 0.90, 1.00];

/// How a run's snapshots (`watch`) or its newest checkpoint (`report`) are swept.
#[derive(clap::Args)]
pub struct RunSweepArgs {
    /// Opponent skills, comma separated.
    #[arg(long, value_delimiter = ',', default_values_t = WATCH_SKILLS, value_parser = parse_skill)]
    pub skills: Vec<f64>,
    /// Matches per skill (and snapshot).
    #[arg(long, default_value_t = 200, value_parser = clap::value_parser!(u64).range(1..))]
    pub matches: u64,
    /// The evaluation seed (each match's own derives from it, the skill and the match's index).
    #[arg(long, default_value_t = tennis_evaluator::sweep::EVALUATION_SEED)]
    pub seed: u64,
    /// Also read the network and the optima in the game as played, on the first N matches of
    /// each skill, by the game's values (`sweep --read`; solved once by `tennis-solve values`).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(2..))]
    pub read: Option<u64>,
    /// Also price every decision of the first N read matches by the game's action values
    /// (`sweep --price`; about a millisecond a decision).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(2..))]
    pub price: Option<u64>,
}

impl RunSweepArgs {
    /// What the sweeps read in the game as played; a one-line error where `--price` asks for
    /// more than `--read` reads.
    pub fn reading(&self) -> Option<GameReading> {
        GameReading::of(self.read, self.price).unwrap_or_else(|e| usage_error(e))
    }
}

/// A playing style with a fixed table (what an exact best response is taken against).
pub fn parse_style(text: &str) -> Result<Opponent, String> {
    let opponent: Opponent = text.parse()?;
    match opponent.table() {
        Some(_) => Ok(opponent),
        None => Err(format!(
            "{opponent}: a style with a fixed table ({})",
            Opponent::STYLES.iter().map(|s| s.name()).collect::<Vec<_>>().join(", ")
        )),
    }
}

/// A bad situation, policy, file or run is the user's error: one line, exit 2.
pub fn usage_error(error: anyhow::Error) -> ! {
    exit_bad_input(format!("{error:#}"))
}

/// An opponent by name: the paper's, or a style.
pub fn parse_opponent(text: &str) -> Result<Opponent, String> {
    text.parse()
}
