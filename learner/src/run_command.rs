//! `tennis-learner run`: the learner service; actors feed it over Zenoh, it publishes weights.

use crate::train_args::TrainArgs;
use std::time::Duration;
use tennis_learner::{LearnerService, ServiceOptions};
use tennis_process::{exit_bad_input, init_logs, Shutdown};
use tennis_protocol::DEFAULT_WINDOW_BATCHES;
use tennis_transport::{open_session_blocking, ZenohArgs};

#[derive(clap::Args)]
pub struct RunArgs {
    #[command(flatten)]
    train: TrainArgs,
    #[command(flatten)]
    zenoh: ZenohArgs,
    /// A weight snapshot every this many updates (and whenever the schedule moves).
    #[arg(long, default_value_t = 100, value_parser = clap::value_parser!(u64).range(1..))]
    publish_every: u64,
    /// Gradient steps the learner may owe before actors are paused (at least 1).
    #[arg(long, default_value_t = 1000.0, value_parser = at_least_one)]
    tolerance: f64,
    /// Transition batches an actor may publish beyond the last one the learner has taken in.
    #[arg(long, default_value_t = DEFAULT_WINDOW_BATCHES, value_parser = clap::value_parser!(u64).range(1..))]
    window: u64,
    /// Seconds between status lines (at least 0.1).
    #[arg(long, default_value_t = 5.0, value_parser = status_interval)]
    status_every: f64,
}

fn at_least_one(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(v) if v >= 1.0 && v.is_finite() => Ok(v),
        _ => Err(format!("{text:?} is not a number >= 1")),
    }
}

fn status_interval(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(v) if (0.1..=3600.0).contains(&v) => Ok(v),
        _ => Err(format!("{text:?} is not a number of seconds in [0.1, 3600]")),
    }
}

pub fn run(args: RunArgs) -> anyhow::Result<()> {
    init_logs(args.train.log_json);
    let shutdown = Shutdown::on_signals()?;
    // The session first: a configuration Zenoh refuses leaves no run directory behind.
    let session = open_session_blocking(&args.zenoh).unwrap_or_else(|e| exit_bad_input(e));
    let learner = args.train.open("distributed")?;
    let directory = learner.directory().to_path_buf();
    let options = ServiceOptions {
        publish_every_updates: args.publish_every,
        tolerance_updates: args.tolerance,
        window_batches: args.window,
        status_every: Duration::from_secs_f64(args.status_every),
    };
    LearnerService::new(&session, learner, options)?.serve(&shutdown)?;
    println!("run directory: {}", directory.display());
    Ok(())
}
