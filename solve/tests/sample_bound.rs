//! The data bound's standard error is the spread the ideal learner's estimate really has: the
//! return's block-minus-neutral margin, estimated from the samples of many independent short
//! training runs (each action's mean target, later values exact), spreads across runs as the bound
//! says and centres on the exact margin.

use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use tennis_sim::{Action, DecisionState, Match, MatchConfig, Phase, Player, Policy, RandomPolicy};
use tennis_solve::sample_bound::decision_bounds;
use tennis_solve::OraclePolicy;

const SKILL: f64 = 0.9;
const EPSILON: f64 = 0.5;
const RUNS: u64 = 80;
const MATCHES_PER_RUN: u64 = 40;

/// One short run's estimate of the return's (block - neutral) value at normal points: each
/// action's mean target over its samples.
fn estimate(run: u64, oracle: &mut OraclePolicy) -> f64 {
    let state = DecisionState::new(false, 0, false);
    let model = oracle.model().clone();
    let mut random = RandomPolicy::new(1_000 + run);
    let mut coin = Xoshiro256PlusPlus::seed_from_u64(2_000 + run);
    let mut sums = [(0.0f64, 0u64); 2];
    for index in 0..MATCHES_PER_RUN {
        let seed = 1_000_000 * (run + 1) + index;
        let mut game = Match::new(MatchConfig::training(SKILL), seed).unwrap();
        while !game.is_over() {
            let action = if coin.random::<f64>() < EPSILON {
                random.select_action(&game)
            } else {
                oracle.select_action(&game)
            };
            let counted = game.phase() == Phase::Return && !game.is_pressure_point();
            let outcome = game.step(action).unwrap();
            let slot = match action {
                Action::ReturnBlock => 0,
                Action::ReturnNeutral => 1,
                _ => continue,
            };
            if counted {
                let (_, next) = model.action_outcomes(state, action);
                let target = match outcome.point_winner {
                    Some(Player::Agent) => 1.0,
                    Some(Player::Opponent) => 0.0,
                    None => next,
                };
                sums[slot].0 += target;
                sums[slot].1 += 1;
            }
        }
    }
    sums[0].0 / sums[0].1 as f64 - sums[1].0 / sums[1].1 as f64
}

#[test]
fn the_bound_is_the_spread_of_the_ideal_estimate() {
    let bound = decision_bounds(SKILL, EPSILON, 400, 7)
        .into_iter()
        .find(|b| b.phase == Phase::Return && !b.state.pressure)
        .expect("returns at normal points are reached");
    assert_eq!(
        (bound.best.action, bound.runner_up.action),
        (Action::ReturnBlock, Action::ReturnNeutral)
    );
    let predicted_se = bound.margin() / bound.z(MATCHES_PER_RUN as f64);

    let mut oracle = OraclePolicy::new(SKILL);
    let estimates: Vec<f64> = (0..RUNS).map(|run| estimate(run, &mut oracle)).collect();
    let n = RUNS as f64;
    let mean = estimates.iter().sum::<f64>() / n;
    let sd = (estimates.iter().map(|e| (e - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
    // The sample sd of 80 normal draws is within 25% of the true one with probability > 0.99
    // (its relative standard error is 1 / sqrt(2 * 79) = 8%).
    assert!(
        (sd / predicted_se - 1.0).abs() < 0.25,
        "estimates spread {sd:.5} across runs, the bound says {predicted_se:.5}"
    );
    // Unbiased: the mean of the runs within 4 standard errors of the exact margin.
    assert!(
        (mean - bound.margin()).abs() < 4.0 * predicted_se / n.sqrt(),
        "mean estimate {mean:.5} against the exact margin {:.5}",
        bound.margin()
    );
    // And the point of the bound: so few matches cannot tell block from neutral.
    assert!(bound.z(MATCHES_PER_RUN as f64) < 0.2);
}
