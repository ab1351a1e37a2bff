//! `report`: a run's report page (report.html, figures inline) and eval-report.md.

use super::{parse_style, usage_error, RunSweepArgs};
use std::path::PathBuf;
use tennis_evaluator::run_report::{RunEvaluation, StyleOptions};
use tennis_process::parse_skill;
use tennis_runlog::RunDirectory;
use tennis_sim::Opponent;

#[derive(clap::Args)]
pub struct ReportArgs {
    /// The run directory (runs/<run-id>), local or distributed.
    run_dir: PathBuf,
    /// For a run without eval.jsonl, its newest checkpoint is swept so.
    #[command(flatten)]
    sweep: RunSweepArgs,
    /// The skill of the action distribution and the strategy map.
    #[arg(long, default_value_t = 0.9, value_parser = parse_skill)]
    map_skill: f64,
    /// A run against playing opponents: its newest checkpoint is played against each style at
    /// this skill (--matches each, fatigue off) beside the exact values...
    #[arg(long, default_value_t = 0.5, value_parser = parse_skill)]
    styles_skill: f64,
    /// ...and its exact strategy map drawn against this style.
    #[arg(long, default_value = "net-rusher", value_parser = parse_style)]
    map_opponent: Opponent,
}

pub fn run(args: ReportArgs) -> anyhow::Result<()> {
    let evaluation = RunEvaluation::from_run_directory(
        &args.run_dir,
        &args.sweep.skills,
        args.sweep.matches,
        args.sweep.seed,
        args.sweep.reading(),
        StyleOptions { skill: args.styles_skill, map_style: args.map_opponent },
    )
    .unwrap_or_else(|e| usage_error(e));
    let run = RunDirectory::new(&args.run_dir);
    println!("{}", evaluation.write(&run, args.map_skill)?.display());
    Ok(())
}
