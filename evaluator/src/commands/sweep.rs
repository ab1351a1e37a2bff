//! `sweep`: matches played to the end at each skill, the paper's metrics and the exact readings.

use super::{parse_opponent, usage_error};
use std::path::PathBuf;
use tennis_evaluator::report::{
    action_usage_table, exact_table, game_read_table, game_regret_table, outcome_table,
    policy_exact_table, regret_table,
};
use tennis_evaluator::sweep::{
    sweep_baseline, Baseline, GameReading, SkillResult, SweepConfig, DEFAULT_SKILLS,
};
use tennis_evaluator::trained::{TabularPolicy, Trained, TrainedPolicy};
use tennis_process::{parse_best_of, parse_skill};
use tennis_runlog::JsonLines;
use tennis_sim::{BestOf, Opponent, RewardMode};

#[derive(clap::Args)]
pub struct SweepArgs {
    /// A baseline policy to evaluate.
    #[arg(long, value_enum, required_unless_present_any = ["checkpoint", "tabular"])]
    policy: Option<Baseline>,
    /// A trained network to evaluate greedily: a checkpoint directory (the network it plays
    /// with) or one of its network files; several (of one shape) are played as one, the mean
    /// of their Q-values.
    #[arg(long, conflicts_with = "policy", num_args = 1..)]
    checkpoint: Vec<PathBuf>,
    /// A run's tabular learner to evaluate greedily, in the table's own rows beside the network's:
    /// a checkpoint directory holding `tabular.msgpack` (a run with `--tabular-bins`) or the file.
    #[arg(long, conflicts_with = "policy")]
    tabular: Option<PathBuf>,
    /// Put both baselines (random and the oracle) in the same table.
    #[arg(long)]
    baselines: bool,
    /// Opponent skills, comma separated.
    #[arg(long, value_delimiter = ',', default_values_t = DEFAULT_SKILLS, value_parser = parse_skill)]
    skills: Vec<f64>,
    /// Matches per skill.
    #[arg(long, default_value_t = 1000, value_parser = clap::value_parser!(u64).range(1..))]
    matches: u64,
    /// The evaluation seed (each match's own derives from it, the skill and the match's index).
    #[arg(long, default_value_t = tennis_evaluator::sweep::EVALUATION_SEED)]
    seed: u64,
    /// Turn fatigue off (the exactly solvable model).
    #[arg(long)]
    no_fatigue: bool,
    /// Sets per match: 1 or 3.
    #[arg(long, default_value = "3", value_parser = parse_best_of)]
    best_of: BestOf,
    /// Reward mode: paper, points or match.
    #[arg(long, default_value = "paper")]
    reward: RewardMode,
    /// Worker threads (default: one per core).
    #[arg(long)]
    threads: Option<usize>,
    /// Append one JSON line per skill to this file.
    #[arg(long)]
    json: Option<PathBuf>,
    /// Also read each deterministic policy's match-win in the game as played on the first N of
    /// these matches by the game's values as a control variate (a few hundredths of a point from
    /// a few thousand matches; the values solved once by `tennis-solve values`).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(2..))]
    read: Option<u64>,
    /// Also price every decision of the first N read matches by the game's action values at the
    /// state reached (score, both fatigues, the point's state): the regret of each choice against
    /// the best action, summed per match (its mean is the shortfall from the game's optimum), by
    /// phase. About a millisecond a decision; needs `--read` of at least N matches.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(2..))]
    price: Option<u64>,
    /// The opponent: paper (the default) or a playing style (baseliner, net-rusher,
    /// counterpuncher, big-server, adaptive): a checkpoint or random play against it, sampled
    /// (its exact values: `standing`).
    #[arg(long, default_value = "paper", value_parser = parse_opponent)]
    opponent: Opponent,
}

pub fn run(args: SweepArgs) -> anyhow::Result<()> {
    if let Some(threads) = args.threads {
        rayon::ThreadPoolBuilder::new().num_threads(threads).build_global()?;
    }
    let config = SweepConfig {
        matches: args.matches,
        seed: args.seed,
        best_of: args.best_of,
        reward_mode: args.reward,
        fatigue: !args.no_fatigue,
        opponent: args.opponent,
    };
    let optimum = matches!(args.policy, Some(Baseline::PointOptimum | Baseline::Optimum));
    if !config.against_paper() && (args.baselines || optimum) {
        usage_error(anyhow::anyhow!(
            "--opponent {}: the optima are the paper opponent's; against a style, `standing` \
             gives the best response's exact value",
            args.opponent
        ));
    }
    if args.read.is_some() && !(config.against_paper() && config.fatigue) {
        usage_error(anyhow::anyhow!(
            "--read: the game's values are solved against the paper's opponent with fatigue on"
        ));
    }
    let reading = GameReading::of(args.read, args.price).unwrap_or_else(|e| usage_error(e));
    let started = std::time::Instant::now();
    let mut results = Vec::new();
    let mut trained: Vec<Box<dyn Trained>> = Vec::new();
    if !args.checkpoint.is_empty() {
        let network = TrainedPolicy::ensemble(&args.checkpoint).unwrap_or_else(|e| usage_error(e));
        trained.push(Box::new(network));
    }
    if let Some(path) = &args.tabular {
        trained.push(Box::new(TabularPolicy::load(path).unwrap_or_else(|e| usage_error(e))));
    }
    for policy in &trained {
        let mut rows = policy.sweep(&args.skills, &config)?;
        if let Some(reading) = reading {
            for row in &mut rows {
                policy.read_in_game(row, reading).unwrap_or_else(|e| usage_error(e));
            }
        }
        results.extend(rows);
    }
    let mut baselines: Vec<Baseline> = args.policy.into_iter().collect();
    if args.baselines {
        baselines.extend(
            [Baseline::Random, Baseline::PointOptimum].iter().filter(|b| args.policy != Some(**b)),
        );
    }
    for baseline in baselines {
        let mut rows =
            sweep_baseline(baseline, &args.skills, &config).unwrap_or_else(|e| usage_error(e));
        if let Some(reading) = reading.filter(|_| baseline != Baseline::Random) {
            for row in &mut rows {
                baseline.read_in_game(row, reading).unwrap_or_else(|e| usage_error(e));
            }
        }
        results.extend(rows);
    }
    // Policies side by side at each skill.
    results.sort_by(|a, b| a.skill.total_cmp(&b.skill));
    tracing::info!(
        rows = results.len(),
        matches_per_row = config.matches,
        seconds = started.elapsed().as_secs_f64(),
        "sweep finished"
    );
    println!("{}", outcome_table(&results));
    println!("Action usage within each phase (%):\n\n{}", action_usage_table(&results));
    if !config.against_paper() {
        return write_sweep_json(args.json.as_deref(), &results);
    }
    println!(
        "Exact regret per decision against the optimum (fatigue-free action values; pp) and \
         agreement with its actions (%):\n\n{}",
        regret_table(&results)
    );
    println!(
        "Exact match-win of each deterministic policy's choices over every state of the \
         fatigue-free model (shown both fatigues at 1; %):\n\n{}",
        policy_exact_table(&results)
    );
    println!(
        "Simulated against exact (the exact values are for the fatigue-free model; %):\n\n{}",
        exact_table(&results)
    );
    if let Some(matches) = args.read {
        println!(
            "Match-win in the game as played (fatigue on), read by the game's values on the first \
             {matches} matches (%):\n\n{}",
            game_read_table(&results)
        );
    }
    if let Some(matches) = args.price {
        println!(
            "Regret priced by the game's action values on the first {matches} matches: per match, \
             summed over each phase's decisions (points of match-win; the total's mean is the \
             shortfall from the game's optimum), and the share of decisions priced at zero (a \
             best action at both grid rows around the state; %):\n\n{}",
            game_regret_table(&results)
        );
    }
    write_sweep_json(args.json.as_deref(), &results)
}

/// Appends the sweep's results to `path` as JSON lines, if a path is given.
fn write_sweep_json(path: Option<&std::path::Path>, results: &[SkillResult]) -> anyhow::Result<()> {
    if let Some(path) = path {
        let mut file = JsonLines::append(path)?;
        for result in results {
            file.write(result)?;
        }
        tracing::info!(path = %path.display(), lines = results.len(), "wrote JSON lines");
    }
    Ok(())
}
