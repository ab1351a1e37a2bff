//! The run's directory and what it keeps: its name, where it is made, resuming, and the
//! checkpoints and training states kept (run-time knobs, not part of the configuration).

use std::path::PathBuf;
use tennis_learner::Keeping;

#[derive(clap::Args)]
#[command(next_help_heading = "Run directory and checkpoints")]
pub struct FilesArgs {
    /// Run directory name under --runs-dir (default: derived from the preset and seed).
    #[arg(long, value_parser = tennis_process::parse_id)]
    pub run_id: Option<String>,
    /// The directory run directories are made in.
    #[arg(long, default_value = "runs")]
    pub runs_dir: PathBuf,
    /// Continue the run from its latest checkpoint.
    #[arg(long)]
    pub resume: bool,
    /// A checkpoint every this many matches (and at the end).
    #[arg(long, default_value_t = 100, value_parser = clap::value_parser!(u64).range(1..))]
    checkpoint_every: u64,
    /// Older than the newest ten, keep only the checkpoints whose matches are a multiple of this
    /// (0: keep every checkpoint).
    #[arg(long, default_value_t = 1000)]
    keep_every: u64,
    /// How many of the newest checkpoints keep the training state that resuming needs (its
    /// replay buffer is most of a checkpoint's bytes).
    #[arg(long, default_value_t = 2, value_parser = clap::value_parser!(u64).range(1..=1000))]
    training_states: u64,
}

impl FilesArgs {
    pub fn keeping(&self) -> Keeping {
        Keeping {
            every: self.checkpoint_every,
            spacing: self.keep_every,
            training_states: self.training_states as usize,
        }
    }
}
