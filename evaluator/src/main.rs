//! The `tennis-evaluator` binary: argument parsing and output around the library.

use anyhow::Context;
use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::time::Duration;
use tennis_evaluator::advisor::{advisor_from_args, AdvisorArgs};
use tennis_evaluator::demo::{demo_text, play_demo, DemoOpponent};
use tennis_evaluator::figures::{
    fatigue_figure, pacing_map_figure, style_map_figure, sweep_figures, training_figure,
    write_figures, TrainingRun,
};
use tennis_evaluator::report::{
    action_usage_table, data_bound_table, exact_table, outcome_table, policy_exact_table,
    regret_table,
};
use tennis_evaluator::run_report::{RunEvaluation, StyleOptions};
use tennis_evaluator::standing::{
    reference_standings, standing_table, style_map_cells, StandingRow,
};
use tennis_evaluator::sweep::{
    read_sweep, sweep_baseline, Baseline, SkillResult, SweepConfig, DEFAULT_SKILLS,
};
use tennis_evaluator::trained::TrainedPolicy;
use tennis_evaluator::watch::{WatchOptions, Watcher};
use tennis_process::{exit_bad_input, init_logs, parse_best_of, parse_skill, Shutdown};
use tennis_protocol::Branching;
use tennis_runlog::{read_json_lines, JsonLines, RunDirectory};
use tennis_sim::predictor::{predict as predict_situation, prediction_text, SituationSpec};
use tennis_sim::sample_bound::decision_bounds;
use tennis_sim::{BestOf, MatchConfig, Opponent, RewardMode, Stream};
use tennis_solve::{OptimumPolicy, Sampled};
use tennis_transport::{open_session_blocking, ZenohArgs};

#[derive(Parser)]
#[command(name = "tennis-evaluator", about = "Evaluate tennis policies over opponent skills")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Play matches to the end at each skill and report the paper's metrics.
    Sweep(SweepArgs),
    /// Draw the paper's figures and the strategy map (SVG and PNG) from sweep JSON lines and
    /// training logs.
    Figures(FiguresArgs),
    /// Follow a distributed run's weight snapshots over Zenoh and sweep them as they come.
    Watch(WatchArgs),
    /// Ask a policy what to play in a situation: values, confidence, regret, reasons.
    Predict(PredictArgs),
    /// Play one match and print it shot by shot.
    Demo(DemoArgs),
    /// Write a run's report page (report.html, figures inline) and eval-report.md.
    Report(ReportArgs),
    /// Against playing opponents, exactly (fatigue off): each checkpoint's match-win against its
    /// own best response (its exploitability) and against each style, beside random play and
    /// the equilibrium.
    Standing(StandingArgs),
    /// How much training data each decision needs: the optimum's margin over the runner-up in
    /// each state against the standard error of an ideal learner that estimates each action's
    /// value from its samples (training matches, the optimum exploring as the actors do).
    DataBound(DataBoundArgs),
    /// Judge a checkpoint against a protocol's targets: it, the game's optimum and the point
    /// optimum on the same matches at each target's skill, its shortfall with a 95% interval and
    /// the verdict; or (`--table`) the protocol's table from the verdicts so far.
    Judge(tennis_evaluator::judge::JudgeArgs),
}

#[derive(clap::Args)]
struct DataBoundArgs {
    /// The opponent skill trained against.
    #[arg(long, default_value_t = 0.9, value_parser = parse_skill)]
    skill: f64,
    /// The actors' exploration rate (the strategy preset's: 0.5).
    #[arg(long, default_value_t = 0.5, value_parser = parse_epsilon)]
    epsilon: f64,
    /// Training matches to state the bound at, comma separated.
    #[arg(long, value_delimiter = ',', default_values_t = [4500, 18000, 40000], value_parser = clap::value_parser!(u64).range(1..))]
    matches: Vec<u64>,
    /// Matches played to count each state's samples per match.
    #[arg(long, default_value_t = 400, value_parser = clap::value_parser!(u64).range(1..))]
    probe_matches: u64,
    /// The decisions the actors branch at (`--branching` of the learner): none, first-shot or
    /// all.
    #[arg(long, default_value = "none")]
    branching: Branching,
    /// List the states reached at least this often per match.
    #[arg(long, default_value_t = 1.0, value_parser = parse_visits)]
    min_visits: f64,
    /// The probe's seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
}

#[derive(clap::Args)]
struct StandingArgs {
    /// Trained networks (checkpoint directories or their online.safetensors).
    #[arg(long, num_args = 0..)]
    checkpoint: Vec<PathBuf>,
    /// Opponent skills, comma separated.
    #[arg(long, value_delimiter = ',', default_values_t = [0.5, 0.7], value_parser = parse_skill)]
    skills: Vec<f64>,
    /// The fatigue the networks are shown (both players), in [0, 1].
    #[arg(long, default_value_t = 0.0, value_parser = parse_skill)]
    fatigue: f64,
    /// Sets per match: 1 or 3.
    #[arg(long, default_value = "3", value_parser = parse_best_of)]
    best_of: BestOf,
    /// Print one JSON line per policy and skill instead of the table.
    #[arg(long)]
    json: bool,
    /// Also draw the one checkpoint's strategy map against this style, exactly, at the first
    /// skill (SVG and PNG in --out).
    #[arg(long, value_parser = parse_style)]
    map: Option<Opponent>,
    /// The directory the strategy map is written to (with --map).
    #[arg(long)]
    out: Option<PathBuf>,
}

#[derive(clap::Args)]
struct ReportArgs {
    /// The run directory (runs/<run-id>), local or distributed.
    run_dir: PathBuf,
    /// For a run without eval.jsonl, its newest checkpoint is swept at these skills...
    #[arg(long, value_delimiter = ',', default_values_t = WATCH_SKILLS, value_parser = parse_skill)]
    skills: Vec<f64>,
    /// ...with this many matches per skill.
    #[arg(long, default_value_t = 200, value_parser = clap::value_parser!(u64).range(1..))]
    matches: u64,
    /// The evaluation seed (each match's own derives from it, the skill and the match's index).
    #[arg(long, default_value_t = tennis_evaluator::sweep::EVALUATION_SEED)]
    seed: u64,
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

#[derive(clap::Args)]
struct PredictArgs {
    #[command(flatten)]
    advisor: AdvisorArgs,
    #[command(flatten)]
    situation: SituationSpec,
    /// Read situations as JSON lines from stdin (the flags' names as keys) instead of the flags.
    #[arg(long)]
    stdin: bool,
    /// The opponent: paper (the default) or a style with a table (baseliner, net-rusher,
    /// counterpuncher, big-server): the exact values and the optimum are then the best response
    /// to it.
    #[arg(long, default_value = "paper", value_parser = parse_opponent)]
    opponent: Opponent,
    /// Print one JSON line per situation.
    #[arg(long)]
    json: bool,
}

#[derive(clap::Args)]
struct DemoArgs {
    #[command(flatten)]
    advisor: AdvisorArgs,
    /// Opponent skill in [0, 1].
    #[arg(long, default_value_t = 0.5, value_parser = parse_skill)]
    skill: f64,
    /// The match's seed.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Stop after this many points.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
    points: Option<u32>,
    /// The opponent: paper (the default), a playing style (baseliner, net-rusher, counterpuncher,
    /// big-server, adaptive), or a checkpoint played greedily from the opponent's seat.
    #[arg(long, default_value = "paper")]
    opponent: String,
    /// Print the transcript as one JSON document.
    #[arg(long)]
    json: bool,
}

#[derive(clap::Args)]
struct WatchArgs {
    /// The run to follow (the learner's --run-id).
    #[arg(long, value_parser = tennis_process::parse_id)]
    run_id: String,
    /// Logs and the report go to <runs-dir>/<run-id>/.
    #[arg(long, default_value = "runs")]
    runs_dir: PathBuf,
    /// Opponent skills, comma separated.
    #[arg(long, value_delimiter = ',', default_values_t = WATCH_SKILLS, value_parser = parse_skill)]
    skills: Vec<f64>,
    /// Matches per skill and snapshot.
    #[arg(long, default_value_t = 200, value_parser = clap::value_parser!(u64).range(1..))]
    matches: u64,
    /// The evaluation seed (each match's own derives from it, the skill and the match's index).
    #[arg(long, default_value_t = tennis_evaluator::sweep::EVALUATION_SEED)]
    seed: u64,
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
    log_json: bool,
}

/// The skills a watched run is swept at: the curriculum's last phase and beyond, where policies
/// differ.
const WATCH_SKILLS: [f64; 4] = [0.50, 0.70, 0.90, 1.00];

#[derive(clap::Args)]
struct FiguresArgs {
    /// Sweep results as JSON lines (`sweep --json`): the agent, the random policy and the optimum.
    #[arg(long, required_unless_present_any = ["train", "game_sample", "game_map"])]
    sweep: Option<PathBuf>,
    /// The game's optimum beside the point optimum in sampled matches (`tennis-solve sample`'s
    /// JSON lines, up to four): both players' fatigue through a match.
    #[arg(long)]
    game_sample: Option<PathBuf>,
    /// The game's optimum's shot by both fatigues at `--map-skill`, best of three, from the
    /// per-user cache (`tennis-solve player`).
    #[arg(long)]
    game_map: bool,
    /// Training logs (`train.jsonl`), drawn on one figure.
    #[arg(long, num_args = 1..)]
    train: Vec<PathBuf>,
    /// The directory the figures are written to.
    #[arg(long)]
    out: PathBuf,
    /// The skill of the action distribution and the strategy map (the sweep's nearest).
    #[arg(long, default_value_t = 0.9, value_parser = parse_skill)]
    map_skill: f64,
}

#[derive(clap::Args)]
struct SweepArgs {
    /// A baseline policy to evaluate.
    #[arg(long, value_enum, required_unless_present = "checkpoint")]
    policy: Option<Baseline>,
    /// A trained network to evaluate greedily: a checkpoint directory (the network it plays
    /// with) or one of its network files; several (of one shape) are played as one, the mean
    /// of their Q-values.
    #[arg(long, conflicts_with = "policy", num_args = 1..)]
    checkpoint: Vec<PathBuf>,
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
    /// The opponent: paper (the default) or a playing style (baseliner, net-rusher,
    /// counterpuncher, big-server, adaptive): a checkpoint or random play against it, sampled
    /// (its exact values: `standing`).
    #[arg(long, default_value = "paper", value_parser = parse_opponent)]
    opponent: Opponent,
}

fn parse_epsilon(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(epsilon) if (0.0..=1.0).contains(&epsilon) => Ok(epsilon),
        _ => Err(format!("{text:?} is not an exploration rate: use a number in [0, 1]")),
    }
}

fn parse_visits(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(visits) if visits >= 0.0 && visits.is_finite() => Ok(visits),
        _ => Err(format!("{text:?} is not a number of visits per match: use one of 0 or more")),
    }
}

fn parse_opponent(text: &str) -> Result<Opponent, String> {
    text.parse()
}

/// A playing style with a fixed table (what an exact best response is taken against).
fn parse_style(text: &str) -> Result<Opponent, String> {
    let opponent: Opponent = text.parse()?;
    match opponent.table() {
        Some(_) => Ok(opponent),
        None => Err(format!(
            "{opponent}: a style with a fixed table ({})",
            Opponent::STYLES.iter().map(|s| s.name()).collect::<Vec<_>>().join(", ")
        )),
    }
}

fn main() -> anyhow::Result<()> {
    let command = Cli::parse().command;
    init_logs(matches!(&command, Command::Watch(args) if args.log_json));
    match command {
        Command::Sweep(args) => sweep(args),
        Command::Figures(args) => figures(args),
        Command::Watch(args) => watch(args),
        Command::Predict(args) => predict(args),
        Command::Demo(args) => demo(args),
        Command::Report(args) => report(args),
        Command::Standing(args) => standing(args),
        Command::DataBound(args) => data_bound(args),
        Command::Judge(args) => {
            tennis_evaluator::judge::run(args).unwrap_or_else(|e| usage_error(e));
            Ok(())
        }
    }
}

fn data_bound(args: DataBoundArgs) -> anyhow::Result<()> {
    let branched = |phase| args.branching.branches(phase);
    let bounds = decision_bounds(args.skill, args.epsilon, branched, args.probe_matches, args.seed);
    println!(
        "# Data bound at skill {:.2}, epsilon {:.2}, branching {} ({} probe matches, seed {})\n",
        args.skill, args.epsilon, args.branching, args.probe_matches, args.seed
    );
    print!("{}", data_bound_table(&bounds, &args.matches, args.min_visits));
    Ok(())
}

fn standing(args: StandingArgs) -> anyhow::Result<()> {
    let networks: Vec<(String, tennis_dqn::QNetwork)> = args
        .checkpoint
        .iter()
        .map(|path| {
            let network = tennis_dqn::checkpoint::load_playing_network(path)
                .with_context(|| format!("loading {}", path.display()))?;
            Ok((format!("dqn:{}", path.display()), network))
        })
        .collect::<anyhow::Result<_>>()
        .unwrap_or_else(|e| usage_error(e));
    if let Some(style) = args.map {
        let [(name, network)] = networks.as_slice() else {
            usage_error(anyhow::anyhow!("--map draws one checkpoint's map: give one --checkpoint"))
        };
        let Some(out) = &args.out else {
            usage_error(anyhow::anyhow!("--map writes its figure into --out DIR: give one"))
        };
        let skill = args.skills[0];
        let actions = tennis_dqn::point_game_actions(network, args.fatigue as f32);
        let cells = style_map_cells(&actions, style, skill);
        for path in write_figures(&[style_map_figure(name, style, skill, &cells)?], out)? {
            eprintln!("{}", path.display());
        }
    }
    let tables: Vec<_> = (networks.iter())
        .map(|(_, network)| tennis_dqn::playing_table(network, args.fatigue as f32, args.best_of))
        .collect();
    let mut rows = Vec::new();
    for &skill in &args.skills {
        rows.extend(reference_standings(skill, args.best_of));
        for ((name, _), table) in networks.iter().zip(&tables) {
            rows.push(StandingRow { policy: name.clone(), standing: table.standing(skill) });
        }
    }
    if args.json {
        for row in &rows {
            let line = serde_json::json!({"policy": row.policy, "standing": row.standing});
            println!("{line}");
        }
    } else {
        println!(
            "Exact standings against playing opponents (fatigue off, best of {}; match-win %):\n\n{}",
            if args.best_of == BestOf::One { 1 } else { 3 },
            standing_table(&rows)
        );
    }
    Ok(())
}

fn report(args: ReportArgs) -> anyhow::Result<()> {
    let evaluation = RunEvaluation::from_run_directory(
        &args.run_dir,
        &args.skills,
        args.matches,
        args.seed,
        StyleOptions { skill: args.styles_skill, map_style: args.map_opponent },
    )
    .unwrap_or_else(|e| usage_error(e));
    let run = RunDirectory::new(&args.run_dir);
    println!("{}", evaluation.write(&run, args.map_skill)?.display());
    Ok(())
}

/// A bad situation, policy, file or run is the user's error: one line, exit 2.
fn usage_error(error: anyhow::Error) -> ! {
    exit_bad_input(format!("{error:#}"))
}

fn predict(args: PredictArgs) -> anyhow::Result<()> {
    let specs: Vec<SituationSpec> = if args.stdin {
        std::io::stdin()
            .lines()
            .enumerate()
            .filter(|(_, line)| line.as_ref().map_or(true, |l| !l.trim().is_empty()))
            .map(|(i, line)| {
                serde_json::from_str(&line?).with_context(|| format!("situation on line {}", i + 1))
            })
            .collect::<anyhow::Result<_>>()
            .unwrap_or_else(|e| usage_error(e))
    } else {
        vec![args.situation]
    };
    // Every situation is checked before any answer is printed.
    let situations: Vec<_> = specs
        .iter()
        .enumerate()
        .map(|(i, spec)| {
            spec.situation().with_context(|| {
                if args.stdin {
                    format!("situation {}", i + 1)
                } else {
                    "situation".to_string()
                }
            })
        })
        .collect::<anyhow::Result<_>>()
        .unwrap_or_else(|e| usage_error(e));
    let skills: Vec<f64> = situations.iter().map(|(_, skill)| *skill).collect();
    let mut advisor =
        advisor_from_args(&args.advisor, 0, &skills).unwrap_or_else(|e| usage_error(e));
    for (i, (situation, skill)) in situations.iter().enumerate() {
        let prediction = predict_situation(advisor.as_mut(), situation, *skill, args.opponent)
            .with_context(|| format!("situation {}", i + 1))
            .unwrap_or_else(|e| usage_error(e));
        if args.json {
            println!("{}", serde_json::to_string(&prediction)?);
        } else {
            println!("{}", prediction_text(&prediction));
        }
    }
    Ok(())
}

fn demo(args: DemoArgs) -> anyhow::Result<()> {
    let opponent = demo_opponent(&args.opponent).unwrap_or_else(|e| usage_error(e));
    let optimum = matches!(args.advisor.policy, Some(Baseline::PointOptimum | Baseline::Optimum));
    if !matches!(opponent, DemoOpponent::Paper) && optimum {
        usage_error(anyhow::anyhow!(
            "--opponent {}: the optima are the paper opponent's (give --checkpoint or \
             --policy random)",
            args.opponent
        ));
    }
    let seed = Stream::Exploration.seed(args.seed, &[]);
    let mut advisor =
        advisor_from_args(&args.advisor, seed, &[args.skill]).unwrap_or_else(|e| usage_error(e));
    let demo = play_demo(advisor.as_mut(), &opponent, args.skill, args.seed, args.points)?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&demo)?);
    } else {
        print!("{}", demo_text(&demo));
    }
    Ok(())
}

/// `--opponent`: a name (paper or a style), or else a checkpoint's path.
fn demo_opponent(text: &str) -> anyhow::Result<DemoOpponent> {
    if let Ok(opponent) = text.parse::<Opponent>() {
        return Ok(match opponent {
            Opponent::Paper => DemoOpponent::Paper,
            style => DemoOpponent::Style(style),
        });
    }
    let path = std::path::Path::new(text);
    let network = tennis_dqn::checkpoint::load_playing_network(path)
        .with_context(|| format!("--opponent {text:?}: neither a style nor a checkpoint"))?;
    Ok(DemoOpponent::Network { name: format!("dqn:{}", path.display()), network })
}

fn watch(args: WatchArgs) -> anyhow::Result<()> {
    let shutdown = Shutdown::on_signals()?;
    rayon::ThreadPoolBuilder::new().num_threads(args.threads.max(1)).build_global()?;
    let options = WatchOptions {
        directory: RunDirectory::of_run(&args.runs_dir, &args.run_id),
        run_id: args.run_id,
        skills: args.skills,
        matches: args.matches,
        seed: args.seed,
        every_updates: args.every_updates,
        every: Duration::from_secs_f64(args.every_seconds),
    };
    let session = open_session_blocking(&args.zenoh)?;
    if let Some(report) = Watcher::new(&session, options)?.watch(&shutdown)? {
        println!("{}", report.display());
    }
    Ok(())
}

fn figures(args: FiguresArgs) -> anyhow::Result<()> {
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
    for path in write_figures(&figures, &args.out)? {
        println!("{}", path.display());
    }
    Ok(())
}

fn sweep(args: SweepArgs) -> anyhow::Result<()> {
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
    let started = std::time::Instant::now();
    let mut results = Vec::new();
    if !args.checkpoint.is_empty() {
        let trained = TrainedPolicy::ensemble(&args.checkpoint).unwrap_or_else(|e| usage_error(e));
        results.extend(trained.sweep(&args.skills, &config)?);
    }
    let mut baselines: Vec<Baseline> = args.policy.into_iter().collect();
    if args.baselines {
        baselines.extend(
            [Baseline::Random, Baseline::PointOptimum].iter().filter(|b| args.policy != Some(**b)),
        );
    }
    for baseline in baselines {
        let rows =
            sweep_baseline(baseline, &args.skills, &config).unwrap_or_else(|e| usage_error(e));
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
