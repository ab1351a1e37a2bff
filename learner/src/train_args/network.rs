//! The network flags: its first weights, what it is shown, its width, the network that plays (the
//! playing average, and the weights a run ends with), and the tabular learner beside it.

use super::{or_none, set};
use tennis_dqn::{Inputs, OutputInit};
use tennis_learner::{FinalWeights, TrainConfig};

#[derive(clap::Args)]
#[command(next_help_heading = "Network")]
pub struct NetworkArgs {
    /// The seed the network's first weights are drawn from instead (a run with --seed S draws
    /// them from S): the same data with other first weights, or the reverse.
    #[arg(long)]
    init_seed: Option<u64>,
    /// What the network is shown: raw (the observation), scaled (each feature to about [0, 1]),
    /// point (the point's state: the score cleared, pressure kept; needs --horizon point),
    /// point-phase (that and a flag for a rally shot) or point-fatigue (the point's state and the
    /// shapes of both fatigues: 1 - f^2 of each, hats of their difference at -0.3 to 0.3).
    #[arg(long)]
    inputs: Option<Inputs>,
    /// The output layers' first weights: uniform (PyTorch's, as the hidden layers'), scaled:F
    /// (that draw times F, 0 < F < 1: every preference small, none tied) or zero (every Q-value
    /// starts at 0, no action preferred anywhere before the data say so; the strategy preset's).
    #[arg(long)]
    output_init: Option<OutputInit>,
    /// The width of the network's hidden layers, each dueling stream half of it: an even number
    /// from 2 to 1024 (the paper's 128; the strategy preset's 64).
    #[arg(long)]
    hidden_units: Option<i64>,
    /// The network that plays (actors, evaluator, checkpoints): an exponential average of the
    /// online weights over about UPDATES updates, or none (the online network itself).
    #[arg(long, value_parser = average_over)]
    average_over: Option<Average>,
    /// The average's span grows to this share of the updates so far, once that is longer than
    /// --average-over's (0.3: about the last 30% of the run at its end).
    #[arg(long)]
    average_share: Option<f64>,
    /// The weights the run ends with (its last checkpoint's playing network, its final snapshot): the
    /// network that plays, or the online network.
    #[arg(long, value_enum)]
    final_weights: Option<FinalWeights>,
    /// Train a tabular learner beside the network on the same batches, each fatigue in BINS equal
    /// bins (1 to 100; needs point inputs, the table's cells): saved as tabular.msgpack in the last
    /// checkpoint, for `tennis-evaluator sweep --tabular`.
    #[arg(long, value_name = "BINS")]
    tabular_bins: Option<u16>,
}

/// `--average-over`: the average's span in updates, or none (the online network plays).
#[derive(Clone, Copy)]
struct Average(Option<u64>);

fn average_over(text: &str) -> Result<Average, String> {
    let updates = or_none(text, |text| match text.parse::<u64>() {
        Ok(updates) if updates >= 1 => Ok(updates),
        _ => Err(format!("{text:?} is neither a number of updates (1 or more) nor none")),
    })?;
    Ok(Average(updates))
}

impl NetworkArgs {
    pub fn apply(&self, c: &mut TrainConfig) {
        if self.init_seed.is_some() {
            c.init_seed = self.init_seed;
        }
        set(&mut c.update.inputs, &self.inputs);
        set(&mut c.update.output_init, &self.output_init);
        set(&mut c.update.hidden_units, &self.hidden_units);
        if let Some(Average(updates)) = self.average_over {
            c.average_over = updates;
        }
        if self.average_share.is_some() {
            c.average_share = self.average_share;
        }
        if let Some(final_weights) = self.final_weights {
            c.final_weights = final_weights;
        }
        if self.tabular_bins.is_some() {
            c.tabular_bins = self.tabular_bins;
        }
    }
}
