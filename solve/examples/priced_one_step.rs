//! What a priced learner sees from the point optimum: at the match's first rally shot (0-0, both
//! nearly fresh, the agent serving), each rally shot played once and the point optimum after it,
//! the point's priced return `±1 + P (F(end) - F(now))` (the learner's `--fatigue-price` with the
//! point as the horizon) sampled in the simulator, every shot on the same match (a copy at the
//! decision, so the differences are paired), beside the points reward alone. Where the priced
//! objective's own best play puts the lob and the neutral rally 0.03 or more above the approach
//! (`tennis-solve priced`), the point optimum's continuation leaves them a few thousandths.
//! `cargo run --release -p tennis-solve --example priced_one_step [-- MATCHES [PRICE...]]`.

use tennis_sim::{Action, Feature, Match, MatchConfig, Phase, Player, Policy, RewardMode};
use tennis_solve::priced::fatigue_potential;
use tennis_solve::OraclePolicy;

const SHOTS: [Action; 4] =
    [Action::RallyAggressive, Action::RallyNeutral, Action::ApproachNet, Action::DefensiveLob];

/// The fatigues' potential at a state.
fn potential(state: &Match) -> f64 {
    let o = state.observation();
    let of = |feature: Feature| f64::from(feature.of(&o));
    fatigue_potential(of(Feature::AgentFatigue), of(Feature::OpponentFatigue))
}

/// The point played on by the point optimum: its winner and the potential at its end.
fn finish(mut state: Match, oracle: &mut OraclePolicy, first: Action) -> (f64, f64) {
    let mut action = first;
    loop {
        let outcome = state.step(action).expect("a valid shot");
        if let Some(winner) = outcome.point_winner {
            return (if winner == Player::Agent { 1.0 } else { -1.0 }, potential(&state));
        }
        action = oracle.select_action(&state);
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let matches: u64 = args.first().map_or(Ok(1_000_000), |a| a.parse()).unwrap_or_else(|_| {
        eprintln!("error: {:?} is not a number of matches", args[0]);
        std::process::exit(2)
    });
    let prices: Vec<f64> = if args.len() > 1 {
        args[1..].iter().map(|a| a.parse().expect("a price")).collect()
    } else {
        vec![3.0, 5.0]
    };
    let mut oracle = OraclePolicy::new(0.9);
    let config = MatchConfig { reward_mode: RewardMode::Points, ..MatchConfig::training(0.9) };
    // Per shot: the points and, per price, the priced return, each less the approach's.
    let mut sums = vec![[0.0f64; 2]; SHOTS.len() * (1 + prices.len())];
    let mut reached = 0u64;
    for seed in 0..matches {
        let mut state = Match::new(config, seed).expect("a valid configuration");
        while !(state.phase() == Phase::Rally && state.rally_length() >= 1) {
            let outcome = state.step(oracle.select_action(&state)).expect("a valid shot");
            if outcome.point_winner.is_some() {
                break;
            }
        }
        if state.score().points_played() > 0 {
            continue; // the first point ended before its first rally shot
        }
        reached += 1;
        let now = potential(&state);
        let played: Vec<(f64, f64)> =
            SHOTS.iter().map(|&shot| finish(state.clone(), &mut oracle, shot)).collect();
        let approach = played[2];
        for (k, &(result, end)) in played.iter().enumerate() {
            let mut add = |slot: usize, x: f64| {
                sums[slot][0] += x;
                sums[slot][1] += x * x;
            };
            add(k, result - approach.0);
            for (p, price) in prices.iter().enumerate() {
                let priced = |(r, e): (f64, f64)| r + price * (e - now);
                add(SHOTS.len() * (1 + p) + k, priced((result, end)) - priced(approach));
            }
        }
    }
    let n = reached as f64;
    println!(
        "skill 0.90, the match's first rally shot, {reached} points reached it: each shot less the approach (points reward units, paired, 95%)"
    );
    println!();
    let header: Vec<String> = std::iter::once("points".to_string())
        .chain(prices.iter().map(|p| format!("priced at {p}")))
        .collect();
    println!("| shot | {} |", header.join(" | "));
    println!("|---|{}", "---|".repeat(header.len()));
    for (k, shot) in SHOTS.iter().enumerate() {
        let cells: Vec<String> = (0..header.len())
            .map(|c| {
                let [s, s2] = sums[SHOTS.len() * c + k];
                let mean = s / n;
                let half = 1.96 * ((s2 / n - mean * mean).max(0.0) / n).sqrt();
                format!("{mean:+.4} ± {half:.4}")
            })
            .collect();
        println!("| {} | {} |", shot.name(), cells.join(" | "));
    }
}
