//! tennis-solve: the command line of the game's solver. `bracket` solves the paper's game with
//! fatigue at each skill and grid under each rounding (or values the point optimum's play in it), and appends one JSON line per solve (the
//! match-win, the time, the bounds' premise checked) to a results file as it goes.

use clap::{Parser, Subcommand};
use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;
use tennis_process::{exit_bad_input, parse_best_of, parse_skill};
use tennis_sim::BestOf;
use tennis_solve::{evaluate, point_optimum, solve, Agent, Breach, GameSpec, Rounding};

#[derive(Parser)]
#[command(about = "The optimum of the game as played (fatigue on), as a bracket")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Solve at each skill and grid spacing, each rounding in turn (down: the lower bound; up:
    /// the upper; interpolate: the estimate).
    Bracket(BracketArgs),
}

#[derive(clap::Args)]
struct BracketArgs {
    /// The opponent skills, each in [0, 1].
    #[arg(long, value_delimiter = ',', default_value = "0.7,0.9,1.0", value_parser = parse_skill)]
    skills: Vec<f64>,
    /// Sets in the match: 1 or 3.
    #[arg(long, default_value = "3", value_parser = parse_best_of)]
    best_of: BestOf,
    /// The opponent's grid spacings, coarse to fine; each must divide 1.
    #[arg(long, value_delimiter = ',', default_value = "0.05", value_parser = parse_spacing)]
    spacings: Vec<f64>,
    /// The roundings of the opponent's fatigue at a point's end, each a solve.
    #[arg(long, value_delimiter = ',', default_value = "down,up,interpolate", value_parser = parse_rounding)]
    roundings: Vec<Rounding>,
    /// Whose play is valued: `optimum` (the game's best play) or `point-optimum` (the point
    /// model's best policy, played whatever the score and the fatigues).
    #[arg(long, default_value = "optimum", value_parser = parse_policy)]
    policy: Policy,
    /// The JSON-lines file each solve is appended to.
    #[arg(long)]
    out: PathBuf,
}

fn parse_spacing(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(h) if h > 0.0 && h <= 1.0 && ((1.0 / h).round() * h - 1.0).abs() < 1e-9 => Ok(h),
        _ => Err(format!("{text:?} is not a grid spacing: use a number in (0, 1] that divides 1")),
    }
}

/// The play a bracket values.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
enum Policy {
    Optimum,
    PointOptimum,
}

fn parse_policy(text: &str) -> Result<Policy, String> {
    match text {
        "optimum" => Ok(Policy::Optimum),
        "point-optimum" => Ok(Policy::PointOptimum),
        other => Err(format!("policy {other:?}: use optimum or point-optimum")),
    }
}

fn parse_rounding(text: &str) -> Result<Rounding, String> {
    match text {
        "down" => Ok(Rounding::Down),
        "up" => Ok(Rounding::Up),
        "interpolate" => Ok(Rounding::Interpolate),
        other => Err(format!("rounding {other:?}: use down, up or interpolate")),
    }
}

/// One solve as the results file records it.
#[derive(serde::Serialize)]
struct Solved {
    policy: Policy,
    best_of: BestOf,
    skill: f64,
    spacing: f64,
    rounding: Rounding,
    match_win: f64,
    seconds: f64,
    threads: usize,
    point_solves: usize,
    monotone_breach: Breach,
}

fn bracket(args: &BracketArgs) -> std::io::Result<()> {
    let mut out = std::fs::OpenOptions::new().create(true).append(true).open(&args.out)?;
    for &spacing in &args.spacings {
        for &skill in &args.skills {
            for &rounding in &args.roundings {
                let spec = GameSpec::paper(skill, args.best_of, spacing);
                let start = Instant::now();
                let solution = match args.policy {
                    Policy::Optimum => solve(&spec, rounding, |_| false),
                    Policy::PointOptimum => {
                        let played = point_optimum(skill);
                        evaluate(&spec, rounding, Agent::PointPolicy(&played), |_| false)
                    }
                };
                let solved = Solved {
                    policy: args.policy,
                    best_of: args.best_of,
                    skill,
                    spacing,
                    rounding,
                    match_win: solution.match_win(),
                    seconds: start.elapsed().as_secs_f64(),
                    threads: rayon::current_num_threads(),
                    point_solves: solution.point_solves,
                    monotone_breach: solution.monotone_breach,
                };
                let line = serde_json::to_string(&solved).expect("a solve serializes");
                println!("{line}");
                writeln!(out, "{line}")?;
            }
        }
    }
    Ok(())
}

fn main() {
    match Cli::parse().command {
        Command::Bracket(args) => {
            if let Err(error) = bracket(&args) {
                exit_bad_input(format!("{}: {error}", args.out.display()));
            }
        }
    }
}
