//! The exploration flags: epsilon's start, decay and floor (an exploring shot draws uniformly
//! among the valid actions).

use super::set;
use tennis_learner::TrainConfig;

#[derive(clap::Args)]
#[command(next_help_heading = "Exploration")]
pub struct ExplorationArgs {
    /// Exploration rate of the first match.
    #[arg(long)]
    epsilon_start: Option<f64>,
    /// Factor on epsilon after every match.
    #[arg(long)]
    epsilon_decay: Option<f64>,
    /// The lowest exploration rate the decay reaches.
    #[arg(long)]
    epsilon_floor: Option<f64>,
}

impl ExplorationArgs {
    pub fn apply(&self, c: &mut TrainConfig) {
        set(&mut c.epsilon.start, &self.epsilon_start);
        set(&mut c.epsilon.decay, &self.epsilon_decay);
        set(&mut c.epsilon.floor, &self.epsilon_floor);
    }
}
