//! The `tennis-learner` binary: argument parsing around the library. `local` runs the paper's loop
//! in one process; `run` serves actors over Zenoh.

use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::time::Duration;
use tennis_dqn::{Algorithm, NextActions, UpdateConfig};
use tennis_learner::{
    train, Curriculum, Learner, LearnerService, LocalTrainer, RunFiles, ServiceOptions, TrainConfig,
};
use tennis_protocol::{init_logs, open_session_blocking, Keys, Shutdown, ZenohArgs};
use tennis_sim::RewardMode;

#[derive(Parser)]
#[command(name = "tennis-learner", about = "Train the paper's Dueling Double DQN")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// The paper's loop in one process.
    Local(TrainArgs),
    /// The learner service: actors feed it over Zenoh; it publishes weights.
    Run(RunArgs),
}

/// What both modes share: the run and its training configuration.
#[derive(clap::Args)]
struct TrainArgs {
    /// Run directory name under --runs-dir (default: derived from the settings and seed).
    #[arg(long)]
    run_id: Option<String>,
    #[arg(long, default_value = "runs")]
    runs_dir: PathBuf,
    #[arg(long, default_value_t = 0)]
    seed: u64,
    #[arg(long, default_value_t = 1500)]
    matches: u64,
    /// Agent shots after which a training match is truncated.
    #[arg(long, default_value_t = 750)]
    max_steps: u32,
    /// dueling-double (the paper), double, dueling or dqn.
    #[arg(long, default_value = "dueling-double")]
    algo: Algorithm,
    /// paper, five-phase or fixed:<skill>.
    #[arg(long, default_value = "paper")]
    curriculum: Curriculum,
    /// Gradient steps per transition (the paper: one). In `run` mode 0 lets actors and learner
    /// run free.
    #[arg(long, visible_alias = "updates-per-transition", default_value_t = 1.0)]
    replay_ratio: f64,
    /// Take the next-state maximum over all ten actions (the paper's code) instead of the valid ones.
    #[arg(long)]
    argmax_all_actions: bool,
    /// Reward mode: paper, points or match.
    #[arg(long, default_value = "paper")]
    reward: RewardMode,
    #[arg(long)]
    no_fatigue: bool,
    #[arg(long, default_value_t = 100)]
    checkpoint_every: u64,
    /// libtorch threads.
    #[arg(long, default_value_t = 1)]
    threads: i32,
    /// Continue the run from its latest checkpoint.
    #[arg(long)]
    resume: bool,
    /// Log as JSON lines.
    #[arg(long)]
    log_json: bool,
}

#[derive(clap::Args)]
struct RunArgs {
    #[command(flatten)]
    train: TrainArgs,
    #[command(flatten)]
    zenoh: ZenohArgs,
    /// A weight snapshot every this many updates (and whenever the schedule moves).
    #[arg(long, default_value_t = 100)]
    publish_every: u64,
    /// Gradient steps the learner may owe before actors are paused.
    #[arg(long, default_value_t = 1000.0)]
    tolerance: f64,
    /// Transition batches an actor may publish beyond the last one the learner has taken in.
    #[arg(long, default_value_t = 4)]
    window: u64,
    /// Seconds between status lines.
    #[arg(long, default_value_t = 5.0)]
    status_every: f64,
}

impl TrainArgs {
    fn config(&self) -> TrainConfig {
        TrainConfig {
            seed: self.seed,
            matches: self.matches,
            max_steps: self.max_steps,
            curriculum: self.curriculum.clone(),
            replay_ratio: self.replay_ratio,
            update: UpdateConfig {
                algorithm: self.algo,
                next_actions: if self.argmax_all_actions {
                    NextActions::All
                } else {
                    NextActions::Valid
                },
                ..UpdateConfig::default()
            },
            reward_mode: self.reward,
            fatigue: !self.no_fatigue,
            checkpoint_every: self.checkpoint_every,
            threads: self.threads,
            ..TrainConfig::default()
        }
    }

    fn run_id(&self, mode: &str) -> String {
        self.run_id.clone().unwrap_or_else(|| {
            format!("{mode}-{}-{}-seed{}", self.algo.name(), self.curriculum, self.seed)
                .replace(':', "_")
        })
    }

    /// A new learner, or the one its latest checkpoint holds, with the run's files.
    fn open(&self, run_id: &str) -> anyhow::Result<(Learner, RunFiles)> {
        let config = self.config();
        let directory = self.runs_dir.join(run_id);
        let opened = if self.resume {
            let checkpoint = RunFiles::latest_checkpoint(&directory).ok_or_else(|| {
                anyhow::anyhow!("--resume: no checkpoint under {}", directory.display())
            })?;
            let learner = Learner::resume(run_id, config.clone(), &checkpoint)?;
            tracing::info!(checkpoint = %checkpoint.display(), matches = learner.matches(), "resuming");
            let files = RunFiles::open(&directory, &config, Some(learner.matches()))?;
            (learner, files)
        } else {
            let files = RunFiles::open(&directory, &config, None)?;
            (Learner::new(run_id, config.clone())?, files)
        };
        tracing::info!(run = %run_id, config = %serde_json::to_string(&config)?, "configuration");
        Ok(opened)
    }
}

fn main() -> anyhow::Result<()> {
    match Cli::parse().command {
        Command::Local(args) => local(args),
        Command::Run(args) => run(args),
    }
}

fn local(args: TrainArgs) -> anyhow::Result<()> {
    init_logs(args.log_json);
    let run_id = args.run_id("local");
    let (learner, mut files) = args.open(&run_id)?;
    let mut local = LocalTrainer::from_learner(learner)?;
    train(&mut local, &mut files)?;
    println!("run directory: {}", files.directory().display());
    Ok(())
}

fn run(args: RunArgs) -> anyhow::Result<()> {
    init_logs(args.train.log_json);
    let shutdown = Shutdown::on_signals()?;
    let run_id = args.train.run_id("distributed");
    Keys::new(&run_id)?;
    let (learner, files) = args.train.open(&run_id)?;
    let directory = files.directory().to_path_buf();
    let session = open_session_blocking(&args.zenoh)?;
    let options = ServiceOptions {
        publish_every_updates: args.publish_every.max(1),
        tolerance_updates: args.tolerance.max(1.0),
        window_batches: args.window.max(1),
        status_every: Duration::from_secs_f64(args.status_every.max(0.1)),
    };
    LearnerService::new(&session, &run_id, learner, files, options)?.serve(&shutdown)?;
    println!("run directory: {}", directory.display());
    Ok(())
}
