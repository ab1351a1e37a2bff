//! The opponent flags: whom training matches are against (the rules' opponent, a mix of styles,
//! the league of the run's own past snapshots, opponent checkpoints).

use super::set;
use std::path::PathBuf;
use tennis_learner::TrainConfig;
use tennis_process::exit_bad_input;
use tennis_protocol::{Sparring, MAX_LEAGUE};
use tennis_sim::Opponent;

#[derive(clap::Args)]
#[command(next_help_heading = "Opponent")]
pub struct OpponentArgs {
    /// The opponent: paper (the paper's scripted opponent, the default) or a playing style:
    /// baseliner, net-rusher, counterpuncher, big-server, adaptive.
    #[arg(long, value_parser = opponent)]
    opponent: Option<Opponent>,
    /// Each match against one of these styles, drawn per match (a mix of styles across all
    /// actors' matches): STYLE,STYLE,...
    #[arg(long, value_parser = styles)]
    opponent_mix: Option<Styles>,
    /// Self-play: the share of matches played against the league of the run's own past
    /// snapshots (the rest against --opponent-mix's styles); 0 is off.
    #[arg(long)]
    league: Option<f64>,
    /// A new league member every this many gradient steps (default 2000; with only
    /// --opponent-checkpoint and no --league, never: the league is those checkpoints).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    league_every: Option<u64>,
    /// Checkpoints to train against: the league's first members (without --league, every match
    /// not against --opponent-mix's styles is against one of them).
    #[arg(long, num_args = 1..)]
    opponent_checkpoint: Vec<PathBuf>,
    /// The league's members explore: each of their shots a random valid one with this
    /// probability (default 0: greedy), so that the learner meets what other choices lead to.
    #[arg(long)]
    league_epsilon: Option<f64>,
    /// League members kept (the newest).
    #[arg(long, default_value_t = 16, value_parser = clap::value_parser!(u64).range(1..=MAX_LEAGUE as u64))]
    league_size: u64,
}

/// An opponent named on the command line (not `external`, which only code can give).
fn opponent(text: &str) -> Result<Opponent, String> {
    text.parse()
}

/// `--opponent-mix`: the playing styles to draw from.
#[derive(Clone)]
struct Styles(Vec<Opponent>);

fn styles(text: &str) -> Result<Styles, String> {
    let styles = text.split(',').map(str::parse).collect::<Result<Vec<Opponent>, String>>()?;
    Sparring::styles(styles.clone()).validate()?;
    Ok(Styles(styles))
}

impl OpponentArgs {
    pub fn apply(&self, c: &mut TrainConfig) {
        set(&mut c.opponent, &self.opponent);
        let styles = self.opponent_mix.clone().map(|Styles(s)| s).unwrap_or_default();
        let fixed_league = self.league.is_none() && !self.opponent_checkpoint.is_empty();
        let league_share = match self.league {
            Some(share) => share,
            None if fixed_league && styles.is_empty() => 1.0,
            None if fixed_league => exit_bad_input(
                "--opponent-checkpoint with --opponent-mix: give --league SHARE, the share of \
                 matches against the checkpoints",
            ),
            None => 0.0,
        };
        let league_every = match (self.league_every, fixed_league) {
            (Some(every), _) => every,
            (None, true) => u64::MAX,
            (None, false) => 2000,
        };
        if !styles.is_empty() || league_share > 0.0 {
            c.sparring = Some(Sparring {
                styles,
                league_share,
                league_every,
                league_size: self.league_size as usize,
                league_epsilon: self.league_epsilon.unwrap_or(0.0),
            });
        }
        if !self.opponent_checkpoint.is_empty() {
            c.opponent_checkpoints = self.opponent_checkpoint.clone();
        }
    }
}
