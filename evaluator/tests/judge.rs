//! Judging a checkpoint against a protocol's targets: the network, the game's optimum and the
//! point optimum play the very matches a sweep and the solver's sampled check play on the same
//! seed, the shortfall is the difference of their wins, and the verdict follows the tolerance.

use tch::Device;
use tennis_dqn::checkpoint::{save, CheckpointContents};
use tennis_dqn::{Architecture, QNetwork, Shape};
use tennis_evaluator::judge::{judge_policy, protocol_table, Target, Verdict, Yardstick};
use tennis_evaluator::sweep::SweepConfig;
use tennis_evaluator::trained::{Trained, TrainedPolicy};
use tennis_sim::{BestOf, Opponent, RewardMode};
use tennis_solve::{paired, solve, GameSpec, GameValues, OptimumPolicy, Rounding};

#[test]
fn the_judge_pairs_the_network_with_both_optima_on_the_sweeps_matches() {
    let dir = std::env::temp_dir().join(format!("tennis-evaluator-judge-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let online = QNetwork::new(Shape::paper(Architecture::Dueling), 5, Device::Cpu);
    let record = serde_json::json!({"note": "untrained"});
    let contents = CheckpointContents {
        online: &online,
        target: None,
        playing: None,
        state: None,
        record: &record,
    };
    save(&dir.join("match-00001"), &contents).unwrap();
    let network = TrainedPolicy::load(&dir.join("match-00001")).unwrap();
    // Best of one on a coarse grid of the opponent's fatigue (0.5): solved in seconds.
    let (skill, matches, seed) = (0.9, 3000, 17);
    let solution =
        solve(&GameSpec::paper(skill, BestOf::One, 0.5), Rounding::Interpolate, |_| true);
    let optima = [Yardstick { optimum: OptimumPolicy::new(&solution), values: None }];
    let strict = [Target { skill, tolerance_points: 0.10 }];
    let verdict = judge_policy(&network, &optima, "pacing", &strict, matches, seed, None).unwrap();
    let row = &verdict.rows[0];
    // The references' outcomes kept in a cache and read back from it give the same verdict.
    let cache = dir.join("references");
    for pass in ["played and kept", "read back"] {
        let cached =
            judge_policy(&network, &optima, "pacing", &strict, matches, seed, Some(&cache))
                .unwrap();
        assert_eq!(cached.rows, verdict.rows, "{pass}");
        assert_eq!(std::fs::read_dir(&cache).unwrap().count(), 1, "{pass}: one file a skill");
    }

    // The network's matches are the sweep's, the optima's the sampled check's: the same wins.
    let config = SweepConfig {
        matches,
        seed,
        best_of: BestOf::One,
        reward_mode: RewardMode::Points,
        fatigue: true,
        opponent: Opponent::Paper,
    };
    let swept = network.sweep(&[skill], &config).unwrap().remove(0).summary;
    assert_eq!(row.network.wins, (swept.win_rate * matches as f64).round() as u64);
    let check = paired(&optima[0].optimum, matches, seed);
    assert_eq!(row.optimum.wins, check.optimum.wins);
    assert_eq!(row.point_optimum.wins, check.point_optimum.wins);
    // The paired shortfall's mean is the difference of the rates; its interval is narrower
    // than the unpaired one would be only where the matches share their luck, and never zero.
    let n = matches as f64;
    let difference = (row.optimum.wins as f64 - row.network.wins as f64) / n;
    assert!((row.shortfall.mean - difference).abs() < 1e-12, "{:?}", row.shortfall);
    let point_difference = (row.point_optimum.wins as f64 - row.network.wins as f64) / n;
    assert!((row.point_shortfall.mean - point_difference).abs() < 1e-12);
    assert!(row.shortfall.half_width > 0.0 && row.shortfall.half_width < 0.05);
    assert!((row.optimum_estimate - solution.match_win()).abs() < 1e-12);
    // Random play beside, far below the optimum (3,000 matches: each rate within 2 points).
    assert!(row.random.rate < row.optimum.rate - 0.1, "{:?} {:?}", row.random, row.optimum);

    // An untrained network is far short of the game's optimum (more than 10 points here): missed
    // at 0.10, met only where the tolerance is wider than its shortfall.
    assert!(row.shortfall.mean > 0.10 && !row.met && !verdict.met, "{row:?}");
    let lenient = [Target { skill, tolerance_points: 100.0 }];
    let met = judge_policy(&network, &optima, "pacing", &lenient, matches, seed, None).unwrap();
    assert!(met.met && met.rows[0].shortfall == row.shortfall);
    // Training too long misses whatever the play; within the limit it changes nothing.
    assert!(!met.clone().timed(301.0, 300.0).met && met.clone().timed(300.0, 300.0).met);
    let met = met.timed(250.0, 300.0);
    // A player of another skill is refused.
    let elsewhere = [Target { skill: 0.7, tolerance_points: 0.1 }];
    assert!(judge_policy(&network, &optima, "pacing", &elsewhere, matches, seed, None).is_err());

    // The verdict's JSON line reads back, and the protocol's table tallies the runs per recipe.
    let mut lines = Vec::new();
    for (run, verdict) in [("1", &verdict), ("2", &met)] {
        let mut labelled: Verdict =
            serde_json::from_str(&serde_json::to_string(verdict).unwrap()).unwrap();
        labelled.labels = [("recipe", "untrained"), ("seed", run)]
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .into();
        lines.push(labelled);
    }
    let read = &lines[0].rows[0];
    assert_eq!(
        (read.network.wins, read.optimum.wins, lines[0].met),
        (row.network.wins, row.optimum.wins, false)
    );
    let table = protocol_table(&lines);
    let row_of = |run: &str| {
        let start = format!("| untrained | {run} | ");
        table
            .lines()
            .find(|l| l.starts_with(&start))
            .unwrap_or_else(|| panic!("{table}"))
            .to_string()
    };
    assert!(row_of("1").contains("(missed) | - |"), "{table}");
    assert!(
        row_of("2").ends_with(" | 250 | met |") && !row_of("2").contains("(missed)"),
        "{table}"
    );
    assert!(row_of("1").ends_with(" | - | missed |"), "{table}");
    assert!(table.contains("| untrained | 2 | 1 | 50% (9–91%) |"), "{table}");

    // Read by the game's values (a control variate) on the first 600 of those matches: the
    // same wins counted, the match-wins read within their intervals of the counts, the
    // shortfall resolved about ten times finer, and the readings kept and read back too.
    let (read_matches, values) = (600, GameValues::new(&solution));
    let read_by = [Yardstick { optimum: OptimumPolicy::new(&solution), values: Some(values) }];
    let read =
        judge_policy(&network, &read_by, "pacing-2", &strict, read_matches, seed, None).unwrap();
    let r = &read.rows[0];
    let counted =
        judge_policy(&network, &optima, "pacing", &strict, read_matches, seed, None).unwrap();
    let c = &counted.rows[0];
    assert_eq!((r.network.wins, r.optimum.wins), (c.network.wins, c.optimum.wins));
    let x = r.read.expect("read by the values");
    for (read, rate) in [(x.network, r.network.rate), (x.optimum, r.optimum.rate)] {
        let counted_half_width = 1.96 * (rate * (1.0 - rate) / read_matches as f64).sqrt();
        assert!(
            (read.mean - rate).abs() < 4.5 / 1.96 * (counted_half_width + read.half_width),
            "{x:?}"
        );
    }
    assert!(r.shortfall.half_width < c.shortfall.half_width / 5.0, "{r:?} {c:?}");
    assert!(r.shortfall.mean > 0.10 && !r.met, "{r:?}");
    assert!(!verdict.markdown().contains("won)") && read.markdown().contains(" read ("));
    for pass in ["played and kept", "read back"] {
        let cached =
            judge_policy(&network, &read_by, "pacing-2", &strict, read_matches, seed, Some(&cache))
                .unwrap();
        assert_eq!(cached.rows, read.rows, "{pass}");
        assert_eq!(
            std::fs::read_dir(&cache).unwrap().count(),
            2,
            "{pass}: one file a skill and reading"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}
