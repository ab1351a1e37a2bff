//! tennis-solve: the command line of the game's solver. `bracket` solves the paper's game with
//! fatigue at each skill and grid under each rounding, and appends one JSON line per solve (the
//! match-win, the time, the bounds' premise checked) to a results file as it goes.

use clap::{Parser, Subcommand};
use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;
use tennis_process::{exit_bad_input, parse_best_of, parse_skill};
use tennis_sim::BestOf;
use tennis_solve::{solve, GameSpec, Rounding};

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
    #[arg(long, value_delimiter = ',', default_value = "0.7,0.9,1.0", value_parser = parse_skill)]
    skills: Vec<f64>,
    #[arg(long, default_value = "3", value_parser = parse_best_of)]
    best_of: BestOf,
    /// The opponent's grid spacings, coarse to fine; each must divide 1.
    #[arg(long, value_delimiter = ',', default_value = "0.05", value_parser = parse_spacing)]
    spacings: Vec<f64>,
    #[arg(long, value_delimiter = ',', default_value = "down,up,interpolate", value_parser = parse_rounding)]
    roundings: Vec<Rounding>,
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
    best_of: BestOf,
    skill: f64,
    spacing: f64,
    rounding: Rounding,
    match_win: f64,
    seconds: f64,
    threads: usize,
    point_solves: usize,
    monotone_breach: tennis_solve::game::Breach,
}

fn bracket(args: &BracketArgs) -> std::io::Result<()> {
    let mut out = std::fs::OpenOptions::new().create(true).append(true).open(&args.out)?;
    for &spacing in &args.spacings {
        for &skill in &args.skills {
            for &rounding in &args.roundings {
                let spec = GameSpec::paper(skill, args.best_of, spacing);
                let start = Instant::now();
                let solution = solve(&spec, rounding, |_| false);
                let solved = Solved {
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
