//! The compute flags: where the networks train, which code takes the gradient step, and over how
//! many threads (run-time knobs, not part of the configuration).

use tennis_dqn::{Compute, UpdateRoute};
use tennis_learner::Preset;
use tennis_process::exit_bad_input;

#[derive(clap::Args)]
#[command(next_help_heading = "Compute")]
pub struct ComputeArgs {
    /// Threads of the update: the kernels route splits each batch over this many (each a share of
    /// the rows; the same step up to rounding), libtorch's autograd uses them as its own (default:
    /// the preset's: the paper's 1, so that its log stays the reference; the strategy and pacing
    /// presets' 2, both cores, which the actors paced by the learner leave mostly idle).
    #[arg(long, value_parser = clap::value_parser!(i32).range(1..=256))]
    threads: Option<i32>,
    /// Where the networks live and train: cpu, cuda or cuda:N.
    #[arg(long, default_value = "cpu")]
    pub device: String,
    /// Which code takes the gradient step: kernels (the hand-written CPU kernels, the CPU's
    /// default) or autograd (libtorch's autograd, on any device; a GPU's default and only route).
    #[arg(long)]
    update: Option<UpdateRoute>,
}

impl ComputeArgs {
    /// The compute these flags ask for, `preset`'s threads where none are given; libtorch's own
    /// threads set to match. A device this machine lacks is the user's to fix.
    pub fn compute(&self, preset: Preset) -> Compute {
        let threads = self.threads.unwrap_or(preset.threads());
        let compute = Compute::parse(&self.device, self.update)
            .map(|compute| Compute { kernel_threads: threads as usize, ..compute })
            .unwrap_or_else(|e| exit_bad_input(format!("--device {}: {e}", self.device)));
        tch::set_num_threads(threads);
        compute
    }
}
