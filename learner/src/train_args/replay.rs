//! The replay flags: the buffer, the batches drawn from it, and which decisions actors send.

use super::set;
use tennis_learner::TrainConfig;
use tennis_protocol::PhaseShares;

#[derive(clap::Args)]
#[command(next_help_heading = "Replay")]
pub struct ReplayArgs {
    /// Transitions per gradient step.
    #[arg(long)]
    batch_size: Option<usize>,
    /// Transitions the replay buffer keeps (the newest).
    #[arg(long)]
    replay_capacity: Option<usize>,
    /// Transitions in the buffer before training starts.
    #[arg(long)]
    learning_starts: Option<usize>,
    /// The share of each phase's decisions actors send to the learner, by phase name:
    /// rally=0.25 sends one rally shot in four, chosen at random (unnamed phases: 1; `all`).
    /// With more --matches, the learner's intake and updates go to the scarce decisions (needs
    /// --n-step 1; the strategy preset's: serve=0.5,rally=0.5).
    #[arg(long)]
    phase_shares: Option<PhaseShares>,
}

impl ReplayArgs {
    pub fn apply(&self, c: &mut TrainConfig) {
        set(&mut c.batch_size, &self.batch_size);
        set(&mut c.replay_capacity, &self.replay_capacity);
        set(&mut c.learning_starts, &self.learning_starts);
        set(&mut c.phase_shares, &self.phase_shares);
    }
}
