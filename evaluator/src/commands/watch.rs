//! `watch`: a distributed run's weight snapshots followed over Zenoh and swept as they come.

use super::RunSweepArgs;
use std::path::PathBuf;
use std::time::Duration;
use tennis_evaluator::watch::{WatchOptions, Watcher};
use tennis_process::Shutdown;
use tennis_runlog::RunDirectory;
use tennis_transport::{open_session_blocking, ZenohArgs};

#[derive(clap::Args)]
pub struct WatchArgs {
    /// The run to follow (the learner's --run-id).
    #[arg(long, value_parser = tennis_process::parse_id)]
    run_id: String,
    /// Logs and the report go to <runs-dir>/<run-id>/.
    #[arg(long, default_value = "runs")]
    runs_dir: PathBuf,
    /// Each snapshot is swept so.
    #[command(flatten)]
    sweep: RunSweepArgs,
    /// Sweep once the newest snapshot is this many updates past the last one swept...
    #[arg(long, default_value_t = 50_000)]
    every_updates: u64,
    /// ...or this many seconds after the last sweep, if a newer snapshot has arrived.
    #[arg(long, default_value_t = 120.0)]
    every_seconds: f64,
    /// Worker threads for the sweeps.
    #[arg(long, default_value_t = 1)]
    threads: usize,
    #[command(flatten)]
    zenoh: ZenohArgs,
    /// Log as JSON lines.
    #[arg(long)]
    pub log_json: bool,
}

pub fn run(args: WatchArgs) -> anyhow::Result<()> {
    let shutdown = Shutdown::on_signals()?;
    rayon::ThreadPoolBuilder::new().num_threads(args.threads.max(1)).build_global()?;
    let read = args.sweep.reading();
    let options = WatchOptions {
        directory: RunDirectory::of_run(&args.runs_dir, &args.run_id),
        run_id: args.run_id,
        skills: args.sweep.skills,
        matches: args.sweep.matches,
        seed: args.sweep.seed,
        read,
        every_updates: args.every_updates,
        every: Duration::from_secs_f64(args.every_seconds),
    };
    let session = open_session_blocking(&args.zenoh)?;
    if let Some(report) = Watcher::new(&session, options)?.watch(&shutdown)? {
        println!("{}", report.display());
    }
    Ok(())
}
