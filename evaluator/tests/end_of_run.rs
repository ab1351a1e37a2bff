//! The end-of-run verdict: a run whose final weights play below its second half's best snapshot by
//! more than `DEGRADED_BY` says so; one within it, or one still training, does not.

use tennis_evaluator::end_of_run::{EndOfRun, DEGRADED_BY};
use tennis_evaluator::eval_log::Snapshot;
use tennis_evaluator::sweep::{sweep_baseline, Baseline, SkillResult, SweepConfig};
use tennis_sim::{BestOf, Opponent, RewardMode};

/// The point optimum's rows at 0.7 and 0.9 (with their exact readings), from a short sweep.
fn optimum_rows() -> Vec<SkillResult> {
    let config = SweepConfig {
        matches: 20,
        seed: 7,
        best_of: BestOf::Three,
        reward_mode: RewardMode::Points,
        fatigue: true,
        opponent: Opponent::Paper,
    };
    let rows = sweep_baseline(Baseline::PointOptimum, &[0.7, 0.9], &config).unwrap();
    assert!(rows.iter().all(|r| r.policy_exact.is_some()), "the optimum has exact readings");
    rows
}

/// The rows with every exact match-win lowered by `by` at `skill`.
fn lowered(rows: &[SkillResult], skill: f64, by: f64) -> Vec<SkillResult> {
    let mut rows = rows.to_vec();
    for row in rows.iter_mut().filter(|r| r.skill == skill) {
        for reading in &mut row.policy_exact.as_mut().unwrap().readings {
            reading.match_win -= by;
        }
    }
    rows
}

fn snapshot(matches: u64, training_over: bool, results: Vec<SkillResult>) -> Snapshot {
    Snapshot {
        version: matches,
        matches_trained: matches,
        training_over,
        results,
        standings: vec![],
    }
}

#[test]
fn a_final_drop_beyond_the_tolerance_is_a_degradation() {
    let rows = optimum_rows();
    let history = vec![
        // The first half does not count: a better snapshot there is not the second half's best.
        snapshot(1_000, false, lowered(&rows, 0.9, -0.05)),
        snapshot(6_000, false, rows.clone()),
        snapshot(8_000, false, rows.clone()),
        snapshot(10_000, true, lowered(&rows, 0.9, 0.004)),
    ];
    let end = EndOfRun::of(&history).expect("a finished run with a second half");
    assert!(end.degraded());
    let worst = end.worst();
    assert_eq!((worst.skill, worst.best_matches), (0.9, 6_000), "the earliest best");
    assert!((worst.drop() - 0.004).abs() < 1e-12, "{}", worst.drop());
    let at_07 = end.skills.iter().find(|s| s.skill == 0.7).unwrap();
    assert_eq!(at_07.drop(), 0.0);
    assert!(end.verdict().starts_with("degraded at its end"), "{}", end.verdict());
    assert!(end.markdown().contains("| 0.90 |"), "{}", end.markdown());
}

#[test]
fn a_drop_within_the_tolerance_or_a_better_end_is_not() {
    let rows = optimum_rows();
    for last in [lowered(&rows, 0.9, 0.5 * DEGRADED_BY), lowered(&rows, 0.7, -0.01)] {
        let history = vec![snapshot(6_000, false, rows.clone()), snapshot(10_000, true, last)];
        let end = EndOfRun::of(&history).unwrap();
        assert!(!end.degraded(), "{}", end.verdict());
        assert!(end.verdict().starts_with("not degraded"), "{}", end.verdict());
    }
}

#[test]
fn no_verdict_before_the_end_or_without_a_second_half() {
    let rows = optimum_rows();
    let running = vec![snapshot(6_000, false, rows.clone()), snapshot(10_000, false, rows.clone())];
    assert_eq!(EndOfRun::of(&running), None, "training goes on");
    let alone = vec![snapshot(4_000, false, rows.clone()), snapshot(10_000, true, rows.clone())];
    assert_eq!(EndOfRun::of(&alone), None, "no other snapshot in the second half");
    assert_eq!(EndOfRun::of(&[]), None);
}
