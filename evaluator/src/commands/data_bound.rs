//! `data-bound`: how much training data each decision needs, against an ideal learner's error.

use tennis_evaluator::report::data_bound_table;
use tennis_process::parse_skill;
use tennis_solve::sample_bound::decision_bounds;

#[derive(clap::Args)]
pub struct DataBoundArgs {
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
    /// List the states reached at least this often per match.
    #[arg(long, default_value_t = 1.0, value_parser = parse_visits)]
    min_visits: f64,
    /// The probe's seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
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

pub fn run(args: DataBoundArgs) -> anyhow::Result<()> {
    let bounds = decision_bounds(args.skill, args.epsilon, args.probe_matches, args.seed);
    println!(
        "# Data bound at skill {:.2}, epsilon {:.2} ({} probe matches, seed {})\n",
        args.skill, args.epsilon, args.probe_matches, args.seed
    );
    print!("{}", data_bound_table(&bounds, &args.matches, args.min_visits));
    Ok(())
}
