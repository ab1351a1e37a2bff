//! The `tennis-evaluator` binary: argument parsing and output around the library, one module a
//! subcommand (`commands`).

mod commands;

use clap::{Parser, Subcommand};
use tennis_process::init_logs;

#[derive(Parser)]
#[command(name = "tennis-evaluator", about = "Evaluate tennis policies over opponent skills")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Play matches to the end at each skill and report the paper's metrics.
    Sweep(commands::sweep::SweepArgs),
    /// Draw the paper's figures and the strategy map (SVG and PNG) from sweep JSON lines and
    /// training logs.
    Figures(commands::figures::FiguresArgs),
    /// Follow a distributed run's weight snapshots over Zenoh and sweep them as they come.
    Watch(commands::watch::WatchArgs),
    /// Ask a policy what to play in a situation: values, confidence, regret, reasons.
    Predict(commands::predict::PredictArgs),
    /// Play one match and print it shot by shot.
    Demo(commands::demo::DemoArgs),
    /// Write a run's report page (report.html, figures inline) and eval-report.md.
    Report(commands::report::ReportArgs),
    /// Against playing opponents, exactly (fatigue off): each checkpoint's match-win against its
    /// own best response (its exploitability) and against each style, beside random play and
    /// the equilibrium.
    Standing(commands::standing::StandingArgs),
    /// How much training data each decision needs: the optimum's margin over the runner-up in
    /// each state against the standard error of an ideal learner that estimates each action's
    /// value from its samples (training matches, the optimum exploring as the actors do).
    DataBound(commands::data_bound::DataBoundArgs),
    /// Judge a checkpoint against a protocol's targets: it, the game's optimum and the point
    /// optimum on the same matches at each target's skill, its shortfall with a 95% interval and
    /// the verdict; or (`--table`) the protocol's table from the verdicts so far.
    Judge(tennis_evaluator::judge::JudgeArgs),
}

fn main() -> anyhow::Result<()> {
    let command = Cli::parse().command;
    init_logs(matches!(&command, Command::Watch(args) if args.log_json));
    match command {
        Command::Sweep(args) => commands::sweep::run(args),
        Command::Figures(args) => commands::figures::run(args),
        Command::Watch(args) => commands::watch::run(args),
        Command::Predict(args) => commands::predict::run(args),
        Command::Demo(args) => commands::demo::run(args),
        Command::Report(args) => commands::report::run(args),
        Command::Standing(args) => commands::standing::run(args),
        Command::DataBound(args) => commands::data_bound::run(args),
        Command::Judge(args) => {
            tennis_evaluator::judge::run(args).unwrap_or_else(|e| commands::usage_error(e));
            Ok(())
        }
    }
}
