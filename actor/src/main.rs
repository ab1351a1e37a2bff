//! The `tennis-actor` binary: argument parsing around the library.

use clap::Parser;
use std::time::Duration;
use tennis_actor::{ActorOptions, ActorService};
use tennis_process::{exit_bad_input, init_logs, Shutdown};
use tennis_sim::derive_seed;
use tennis_transport::{open_session_blocking, ZenohArgs};

#[derive(Parser)]
#[command(name = "tennis-actor", about = "Play matches for a tennis-rl learner over Zenoh")]
struct Cli {
    /// The run to join (the learner's --run-id).
    #[arg(long, value_parser = tennis_process::parse_id)]
    run_id: String,
    /// This actor's name, unique within the run (default: actor-<pid>).
    #[arg(long, value_parser = tennis_process::parse_id)]
    actor_id: Option<String>,
    /// Mixed with the actor id, so actors with the same seed play different matches.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Matches played side by side, one batched forward pass per step (1 to 256).
    #[arg(long, default_value_t = 16, value_parser = clap::value_parser!(u16).range(1..=256))]
    lockstep: u16,
    /// Transitions per published batch.
    #[arg(long, default_value_t = 256, value_parser = clap::value_parser!(u32).range(1..))]
    batch: u32,
    /// A batch is published at the latest this many milliseconds after it was started.
    #[arg(long, default_value_t = 100)]
    flush_ms: u64,
    /// Play at this opponent skill instead of the learner's curriculum.
    #[arg(long, value_parser = tennis_process::parse_skill)]
    skill: Option<f64>,
    /// Seconds between status lines.
    #[arg(long, default_value_t = 10.0)]
    status_every: f64,
    /// libtorch threads.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(i32).range(1..))]
    threads: i32,
    #[command(flatten)]
    zenoh: ZenohArgs,
    /// Log as JSON lines.
    #[arg(long)]
    log_json: bool,
}

/// FNV-1a, to fold the actor id into its seed.
fn id_hash(id: &str) -> u64 {
    id.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| (h ^ u64::from(b)).wrapping_mul(0x1000_0000_01b3))
}

fn main() -> anyhow::Result<()> {
    let cli = Cli::parse();
    init_logs(cli.log_json);
    let shutdown = Shutdown::on_signals()?;
    tch::set_num_threads(cli.threads);
    let actor_id = cli.actor_id.unwrap_or_else(|| format!("actor-{}", std::process::id()));
    let options = ActorOptions {
        run_id: cli.run_id,
        seed: derive_seed(&[cli.seed, id_hash(&actor_id)]),
        actor_id,
        lockstep: usize::from(cli.lockstep),
        batch_transitions: cli.batch as usize,
        flush_every: Duration::from_millis(cli.flush_ms),
        fixed_skill: cli.skill,
        status_every: Duration::from_secs_f64(cli.status_every.max(0.1)),
    };
    let session = open_session_blocking(&cli.zenoh).unwrap_or_else(|e| exit_bad_input(e));
    ActorService::new(&session, options)?.serve(&shutdown)?;
    Ok(())
}
