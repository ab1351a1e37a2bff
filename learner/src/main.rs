//! The `tennis-learner` binary: argument parsing around the library.

use clap::{Parser, Subcommand};
use std::io::IsTerminal;
use std::path::PathBuf;
use tennis_dqn::{Algorithm, NextActions, UpdateConfig};
use tennis_learner::{train, Curriculum, LocalTrainer, RunFiles, TrainConfig};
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
    Local(LocalArgs),
}

#[derive(clap::Args)]
struct LocalArgs {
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
    /// Gradient steps per environment step.
    #[arg(long, default_value_t = 1.0)]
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

fn main() -> anyhow::Result<()> {
    let cli = Cli::parse();
    let Command::Local(args) = cli.command;
    let logs = tracing_subscriber::fmt()
        .with_writer(std::io::stderr)
        .with_ansi(std::io::stderr().is_terminal());
    if args.log_json {
        logs.json().init();
    } else {
        logs.init();
    }
    let config = TrainConfig {
        seed: args.seed,
        matches: args.matches,
        max_steps: args.max_steps,
        curriculum: args.curriculum.clone(),
        replay_ratio: args.replay_ratio,
        update: UpdateConfig {
            algorithm: args.algo,
            next_actions: if args.argmax_all_actions {
                NextActions::All
            } else {
                NextActions::Valid
            },
            ..UpdateConfig::default()
        },
        reward_mode: args.reward,
        fatigue: !args.no_fatigue,
        checkpoint_every: args.checkpoint_every,
        threads: args.threads,
        ..TrainConfig::default()
    };
    let run_id = args.run_id.unwrap_or_else(|| {
        format!("local-{}-{}-seed{}", args.algo.name(), args.curriculum, args.seed)
            .replace(':', "_")
    });
    let directory = args.runs_dir.join(&run_id);
    let (mut local, mut files) = if args.resume {
        let checkpoint = RunFiles::latest_checkpoint(&directory).ok_or_else(|| {
            anyhow::anyhow!("--resume: no checkpoint under {}", directory.display())
        })?;
        let local = LocalTrainer::resume(&run_id, config.clone(), &checkpoint)?;
        tracing::info!(checkpoint = %checkpoint.display(), matches = local.matches(), "resuming");
        let files = RunFiles::open(&directory, &config, Some(local.matches()))?;
        (local, files)
    } else {
        let files = RunFiles::open(&directory, &config, None)?;
        (LocalTrainer::new(&run_id, config.clone())?, files)
    };
    tracing::info!(run = %run_id, config = %serde_json::to_string(&config)?, "configuration");
    train(&mut local, &mut files)?;
    println!("run directory: {}", files.directory().display());
    Ok(())
}
