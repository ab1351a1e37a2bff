//! Raw simulator throughput on one core: whole matches played back to back, reported in steps per
//! second. Run with `cargo bench -p tennis-sim` (optionally `-- <seconds per policy>`).

use std::hint::black_box;
use std::time::{Duration, Instant};
use tennis_sim::{play_out, Match, MatchConfig, Opponent, Policy, RandomPolicy, StylePolicy};

fn measure(name: &str, budget: Duration, mut policy: impl Policy) {
    let config = MatchConfig::evaluation(0.5);
    let (mut steps, mut matches, mut seed) = (0u64, 0u64, 0u64);
    let started = Instant::now();
    while started.elapsed() < budget {
        for _ in 0..256 {
            let mut state = Match::new(config, seed).expect("valid configuration");
            play_out(&mut state, &mut policy).expect("baseline policies play valid actions");
            steps += u64::from(black_box(state.stats()).steps);
            matches += 1;
            seed += 1;
        }
    }
    let seconds = started.elapsed().as_secs_f64();
    println!(
        "{name:<9} skill 0.50, fatigue on: {:>6.1} M steps/s ({matches} matches, {steps} steps, {:.1} ns/step)",
        steps as f64 / seconds / 1e6,
        seconds * 1e9 / steps as f64
    );
}

fn main() {
    let seconds = std::env::args().skip(1).find_map(|a| a.parse::<f64>().ok()).unwrap_or(3.0);
    let budget = Duration::from_secs_f64(seconds);
    measure("random", budget, RandomPolicy::new(7));
    measure("baseliner", budget, StylePolicy::new(Opponent::Baseliner, 7).expect("a style"));
}
