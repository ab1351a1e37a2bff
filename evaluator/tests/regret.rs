//! The exact regret of a sweep: zero for the optimum, and for the uniformly random policy the
//! exact mean gap over the valid actions of the states it visited, within sampling error.

use std::collections::BTreeMap;
use tennis_evaluator::metrics::decision_regret;
use tennis_evaluator::sweep::{sweep_baseline, Baseline, SweepConfig};
use tennis_sim::{
    play_out, BestOf, DecisionKind, DecisionTally, Match, MatchConfig, RandomPolicy, RewardMode,
};
use tennis_solve::{PointModel, PointObjective};

#[test]
fn the_optimum_has_no_regret_and_agrees_with_itself() {
    let config = SweepConfig {
        matches: 100,
        seed: 3,
        best_of: BestOf::Three,
        reward_mode: RewardMode::Paper,
        fatigue: true,
        opponent: tennis_sim::Opponent::Paper,
    };
    let results = sweep_baseline(Baseline::PointOptimum, &[0.5, 0.9], &config).unwrap();
    for result in results {
        assert_eq!(result.summary.regret.len(), 5, "four kinds and all");
        for (kind, d) in &result.summary.regret {
            assert!(d.decisions > 0, "{kind}");
            assert!(d.regret < 1e-12, "{kind}: {}", d.regret);
            assert_eq!(d.agreement, 1.0, "{kind}");
        }
    }
}

#[test]
fn random_play_gives_up_the_mean_gap_of_the_states_it_visits() {
    let skill = 0.9;
    let model = PointModel::solve(skill, PointObjective::WinMaximising);
    let mut tally = DecisionTally::default();
    for seed in 0..300u64 {
        let mut state = Match::new(MatchConfig::evaluation(skill), seed).unwrap();
        play_out(&mut state, &mut RandomPolicy::new(1000 + seed)).unwrap();
        tally.add(state.decisions());
    }
    // Per kind: decisions, expected regret sum, and the variance of the sum under uniform choice.
    let mut expected: BTreeMap<&str, (u64, f64, f64)> = BTreeMap::new();
    let mut states: BTreeMap<_, u64> = BTreeMap::new();
    for (state, action, count) in tally.iter() {
        *states.entry((state, action.phase().index())).or_default() += count;
    }
    for (&(state, phase), &n) in &states {
        let phase = tennis_sim::Phase::ALL[phase];
        let gaps: Vec<f64> = phase.actions().iter().map(|&a| model.regret(state, a)).collect();
        let mean = gaps.iter().sum::<f64>() / gaps.len() as f64;
        let variance = gaps.iter().map(|g| (g - mean).powi(2)).sum::<f64>() / gaps.len() as f64;
        let entry = expected.entry(DecisionKind::of(phase, state.agent_at_net).name()).or_default();
        entry.0 += n;
        entry.1 += mean * n as f64;
        entry.2 += variance * n as f64;
    }
    let observed = decision_regret(&tally, &model);
    for (kind, (n, sum, variance)) in expected {
        let found = observed[kind];
        assert_eq!(found.decisions, n);
        let (mean, standard_error) = (sum / n as f64, variance.sqrt() / n as f64);
        assert!(
            (found.regret - mean).abs() < 4.5 * standard_error,
            "{kind}: {} against the exact mean gap {mean} (standard error {standard_error})",
            found.regret
        );
        // Uniform choice agrees with the optimum about once in as many actions as the phase has.
        let actions = if kind == "serve" || kind == "return" { 3.0 } else { 4.0 };
        let p = 1.0 / actions;
        let se = (p * (1.0 - p) / n as f64).sqrt();
        assert!((found.agreement - p).abs() < 4.5 * se, "{kind}: agreement {}", found.agreement);
    }
}
