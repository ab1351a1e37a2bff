//! The `tennis-learner` binary: argument parsing around the library. `local` runs the paper's loop
//! in one process; `run` serves actors over Zenoh (`run_command`); `config` prints what either
//! would train with (`config_command`); all read `train_args`.

mod config_command;
mod run_command;
mod train_args;

use clap::{Parser, Subcommand};
use run_command::RunArgs;
use tennis_learner::LocalRun;
use tennis_process::init_logs;
use train_args::TrainArgs;

#[derive(Parser)]
#[command(
    name = "tennis-learner",
    about = "Train the Dueling Double DQN: the paper's settings or the strategy recipe"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// The training loop in one process.
    Local(TrainArgs),
    /// The learner service: actors feed it over Zenoh; it publishes weights.
    Run(RunArgs),
    /// Print the configuration these flags train with (the preset, the flags applied, checked),
    /// one row a setting; nothing is written.
    Config(TrainArgs),
}

fn main() -> anyhow::Result<()> {
    match Cli::parse().command {
        Command::Local(args) => local(args),
        Command::Run(args) => run_command::run(args),
        Command::Config(args) => config_command::print(&args),
    }
}

fn local(args: TrainArgs) -> anyhow::Result<()> {
    init_logs(args.log_json);
    let mut local = LocalRun::new(args.open("local")?)?;
    local.train()?;
    println!("run directory: {}", local.learner().directory().display());
    Ok(())
}
