//! `figures`: the paper's figures, the strategy map and the game's optimum's figures from result files.

use super::usage_error;
use std::path::PathBuf;
use tennis_evaluator::figures::{
    exploitability_figure, fatigue_figure, pacing_by_score_figure, pacing_map_figure,
    sweep_figures, training_figure, write_figures, ExploitabilityCurve, TrainingRun,
};
use tennis_evaluator::sweep::read_sweep;
use tennis_process::parse_skill;
use tennis_runlog::read_json_lines;
use tennis_sim::MatchConfig;
use tennis_solve::{OptimumPolicy, Sampled};

#[derive(clap::Args)]
pub struct FiguresArgs {
    /// Sweep results as JSON lines (`sweep --json`): the agent, the random policy and the optimum.
    #[arg(long, required_unless_present_any = ["train", "game_sample", "game_map", "selfplay"])]
    sweep: Option<PathBuf>,
    /// The game's optimum beside the point optimum in sampled matches (`tennis-solve sample`'s
    /// JSON lines, up to four): both players' fatigue through a match.
    #[arg(long)]
    game_sample: Option<PathBuf>,
    /// The game's optimum's shot by both fatigues at `--map-skill`, best of three, and its first
    /// rally shot by the point's stake over every score, from the per-user cache (`tennis-solve
    /// player`).
    #[arg(long)]
    game_map: bool,
    /// Training logs (`train.jsonl`), drawn on one figure.
    #[arg(long, num_args = 1..)]
    train: Vec<PathBuf>,
    /// Self-playing runs' directories (their `eval.jsonl`): each one's exact exploitability over
    /// training, beside random play's and the equilibrium's.
    #[arg(long, num_args = 1..)]
    selfplay: Vec<PathBuf>,
    /// The directory the figures are written to.
    #[arg(long)]
    out: PathBuf,
    /// The skill of the action distribution and the strategy map (the sweep's nearest).
    #[arg(long, default_value_t = 0.9, value_parser = parse_skill)]
    map_skill: f64,
}

pub fn run(args: FiguresArgs) -> anyhow::Result<()> {
    let mut figures = Vec::new();
    if let Some(path) = &args.sweep {
        let results = read_sweep(path).unwrap_or_else(|e| usage_error(e));
        figures.extend(sweep_figures(&results, args.map_skill)?);
    }
    if let Some(path) = &args.game_sample {
        let samples: Vec<Sampled> = read_json_lines(path).unwrap_or_else(|e| usage_error(e));
        figures.push(fatigue_figure(&samples).unwrap_or_else(|e| usage_error(e)));
    }
    if args.game_map {
        let best_of = MatchConfig::evaluation(args.map_skill).best_of;
        let player = OptimumPolicy::cached(args.map_skill, best_of)
            .unwrap_or_else(|e| usage_error(anyhow::anyhow!(e)));
        figures.push(pacing_map_figure(&player)?);
        figures.push(pacing_by_score_figure(&player)?);
    }
    if !args.train.is_empty() {
        let runs: Vec<TrainingRun> = args
            .train
            .iter()
            .map(|path| TrainingRun::read(path))
            .collect::<anyhow::Result<_>>()
            .unwrap_or_else(|e| usage_error(e));
        figures.push(training_figure(&runs)?);
    }
    if !args.selfplay.is_empty() {
        let runs: Vec<ExploitabilityCurve> = (args.selfplay.iter())
            .map(|run| ExploitabilityCurve::read(run))
            .collect::<anyhow::Result<_>>()
            .unwrap_or_else(|e| usage_error(e));
        figures.push(exploitability_figure(&runs).unwrap_or_else(|e| usage_error(e)));
    }
    for path in write_figures(&figures, &args.out)? {
        println!("{}", path.display());
    }
    Ok(())
}
