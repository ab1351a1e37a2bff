//! Where a training run's data lie in the fatigue plane, by how its matches start and where they
//! are cut (`--start-fatigue`, `--max-steps`): matches at 0.90 played as the actors play once
//! their network plays the point optimum (it, exploring with probability 0.5), each decision's
//! two fatigues tallied. The share at the ceiling (both fatigues 0.95 or more) is what a network
//! fitting one advantage for the whole plane weighs its choice by
//! (docs/results/pacing-protocol.md, "Exploring starts and the fatigues' shapes").
//!
//!   cargo run --release -p tennis-solve --example fatigue_share -- [MATCHES]

use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use tennis_sim::rules::TRAINING_MAX_STEPS;
use tennis_sim::{Match, MatchConfig, Policy, RandomPolicy, StartFatigue, Stream};
use tennis_solve::oracle::OraclePolicy;

const SKILL: f64 = 0.9;
const EPSILON: f64 = 0.5;

fn main() {
    let matches: u64 = match std::env::args().nth(1).map(|a| a.parse()) {
        None => 2000,
        Some(Ok(n)) if n > 0 => n,
        Some(_) => {
            eprintln!("error: MATCHES is a whole number of matches, at least 1");
            std::process::exit(2);
        }
    };
    let mut oracle = OraclePolicy::new(SKILL);
    println!(
        "| start | cut (agent shots) | decisions a match | at the ceiling (both >= 0.95) % | \
         either below 0.5 % | agent fatigue, mean | fatigues over 0.1 apart % |"
    );
    println!("|---|---|---|---|---|---|---|");
    for (start, cut) in [
        (StartFatigue::Fresh, TRAINING_MAX_STEPS),
        (StartFatigue::Fresh, 300),
        (StartFatigue::Fresh, 150),
        (StartFatigue::Uniform, TRAINING_MAX_STEPS),
        (StartFatigue::Uniform, 150),
    ] {
        let config = MatchConfig { max_steps: cut, ..MatchConfig::training(SKILL) };
        let (mut decisions, mut ceiling, mut low, mut apart, mut agent_sum) =
            (0u64, 0u64, 0u64, 0u64, 0.0);
        for index in 0..matches {
            let seed = |stream: Stream| stream.seed(1, &[index]);
            let mut draws = Xoshiro256PlusPlus::seed_from_u64(seed(Stream::StartFatigue));
            let mut state = Match::new(config, seed(Stream::Match))
                .expect("a valid configuration")
                .starting_with_fatigue(start.draw(&mut draws));
            let mut random = RandomPolicy::new(seed(Stream::Exploration));
            let mut coin = Xoshiro256PlusPlus::seed_from_u64(seed(Stream::Keep));
            while !state.is_over() {
                let (agent, opponent) = state.fatigue();
                decisions += 1;
                ceiling += u64::from(agent >= 0.95 && opponent >= 0.95);
                low += u64::from(agent < 0.5 || opponent < 0.5);
                apart += u64::from((agent - opponent).abs() > 0.1);
                agent_sum += agent;
                let action = if coin.random::<f64>() < EPSILON {
                    random.select_action(&state)
                } else {
                    oracle.select_action(&state)
                };
                state.step(action).expect("the policies play valid actions");
            }
        }
        let share = |count: u64| 100.0 * count as f64 / decisions as f64;
        println!(
            "| {start} | {cut} | {:.0} | {:.1} | {:.1} | {:.3} | {:.1} |",
            decisions as f64 / matches as f64,
            share(ceiling),
            share(low),
            agent_sum / decisions as f64,
            share(apart)
        );
    }
}
