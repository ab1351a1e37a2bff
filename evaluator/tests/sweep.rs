//! The sweep end to end: reproducible whatever the number of threads, tables and JSON complete.

use tennis_evaluator::report::{action_usage_table, exact_table, outcome_table};
use tennis_evaluator::sweep::{sweep_baseline, Baseline, SkillResult, SweepConfig};
use tennis_sim::{BestOf, RewardMode};

fn config(matches: u64) -> SweepConfig {
    SweepConfig {
        matches,
        seed: 7,
        best_of: BestOf::Three,
        reward_mode: RewardMode::Paper,
        fatigue: true,
        opponent: tennis_sim::Opponent::Paper,
    }
}

fn run_with_threads(threads: usize, baseline: Baseline) -> Vec<SkillResult> {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    pool.install(|| sweep_baseline(baseline, &[0.5, 0.9], &config(400)).unwrap())
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    for baseline in [Baseline::Random, Baseline::PointOptimum] {
        let one = run_with_threads(1, baseline);
        let two = run_with_threads(2, baseline);
        for (a, b) in one.iter().zip(&two) {
            // Integer tallies are exact; float sums may differ in their last bits with the order
            // in which threads merge.
            assert_eq!(a.summary.matches, 400);
            assert_eq!(a.summary.win_rate, b.summary.win_rate);
            assert_eq!(a.summary.serve_points, b.summary.serve_points);
            assert_eq!(a.summary.action_counts, b.summary.action_counts);
            assert!((a.summary.return_mean - b.summary.return_mean).abs() < 1e-9);
        }
    }
}

#[test]
fn a_different_seed_gives_different_matches() {
    let a = sweep_baseline(Baseline::Random, &[0.8], &config(300)).unwrap();
    let b =
        sweep_baseline(Baseline::Random, &[0.8], &SweepConfig { seed: 8, ..config(300) }).unwrap();
    assert_ne!(a[0].summary.action_counts, b[0].summary.action_counts);
}

#[test]
fn the_oracle_beats_random_where_policies_differ() {
    // At skill 0.9 the exact match-win probabilities are 64.1% (oracle) and 34.1% (random), so
    // 1000 matches each separate them by far more than their 95% intervals.
    let oracle = &sweep_baseline(Baseline::PointOptimum, &[0.9], &config(1000)).unwrap()[0];
    let random = &sweep_baseline(Baseline::Random, &[0.9], &config(1000)).unwrap()[0];
    assert!(
        oracle.summary.win_ci95.0 > random.summary.win_ci95.1,
        "{:?} vs {:?}",
        oracle.summary.win_ci95,
        random.summary.win_ci95
    );
    let oracle_usage = &oracle.summary.action_usage;
    assert_eq!(
        oracle_usage["serve"]["serve_flat_wide"], 1.0,
        "the oracle always serves flat and wide"
    );
    assert_eq!(oracle_usage["return"]["return_block"], 1.0);
}

#[test]
fn tables_and_json_lines_cover_every_skill() {
    let results = sweep_baseline(Baseline::PointOptimum, &[0.4, 0.6, 1.0], &config(50)).unwrap();
    for table in [outcome_table(&results), action_usage_table(&results), exact_table(&results)] {
        assert_eq!(table.lines().count(), 2 + results.len(), "{table}");
    }
    assert!(outcome_table(&results).contains("| point-optimum | 0.60 | 50 |"));
    for result in &results {
        let line = serde_json::to_string(result).unwrap();
        let back: SkillResult = serde_json::from_str(&line).unwrap();
        assert_eq!(back.summary.action_counts, result.summary.action_counts);
        assert_eq!(back.skill, result.skill);
    }
}

#[test]
fn an_invalid_skill_is_an_error() {
    assert!(sweep_baseline(Baseline::Random, &[1.5], &config(10)).is_err());
}

#[test]
fn a_sweep_against_a_playing_style_matches_the_exact_point_game_and_drops_the_papers_values() {
    let config = SweepConfig {
        fatigue: false,
        opponent: tennis_sim::Opponent::Baseliner,
        reward_mode: RewardMode::Points,
        ..config(3000)
    };
    let result = &sweep_baseline(Baseline::Random, &[0.5], &config).unwrap()[0];
    assert!(result.summary.regret.is_empty() && result.exact.is_none(), "the paper's values");
    // Random play against the baseliner, exactly: the point game with the uniform side.
    let standing = tennis_evaluator::standing::reference_standings(0.5, BestOf::Three);
    let exact = standing[0].standing.against_styles["baseliner"];
    let se = (exact * (1.0 - exact) / 3000.0).sqrt();
    let sampled = result.summary.win_rate;
    assert!((sampled - exact).abs() < 4.5 * se, "sampled {sampled} against exact {exact}");
}
