//! The game's optimum as a player of the simulator: with fatigue off it plays the point
//! optimum's shot at every decision of real matches (the score, the point's state and the
//! fatigues read from the match as the solve keys them), read back from its file; with fatigue on
//! it beats the point optimum in paired matches, as the solve says it should.

use tennis_sim::tennis_match::Match;
use tennis_sim::{derive_seed, BestOf, MatchConfig, Policy, Score};
use tennis_solve::OraclePolicy;
use tennis_solve::{paired, solve, GameSpec, OptimumPolicy, Rounding};

#[test]
fn without_fatigue_it_plays_the_point_optimum_shot_for_shot() {
    for best_of in [BestOf::One, BestOf::Three] {
        for skill in [0.5, 0.9] {
            let solution =
                solve(&GameSpec::fatigue_free(skill, best_of), Rounding::Interpolate, |_| true);
            let built = OptimumPolicy::new(&solution);
            // Saved and read back, as the cache keeps it.
            let path = std::env::temp_dir()
                .join(format!("tennis-solve-player-{}.msgpack", std::process::id()));
            built.save(&path).unwrap();
            let optimum = OptimumPolicy::load(&path).unwrap();
            std::fs::remove_file(&path).unwrap();
            assert_eq!(optimum.runs(), built.runs());
            let mut point_optimum = OraclePolicy::new(skill);
            let config = MatchConfig { best_of, fatigue: false, ..MatchConfig::evaluation(skill) };
            let mut decisions = 0;
            for index in 0..300 {
                let mut state = Match::new(config, derive_seed(&[17, index])).expect("a config");
                while !state.is_over() {
                    let expected = point_optimum.select_action(&state);
                    assert_eq!(
                        (&optimum).select_action(&state),
                        expected,
                        "{best_of:?} {skill} match {index}"
                    );
                    state.step(expected).expect("a valid action");
                    decisions += 1;
                }
            }
            assert!(decisions > 300 * 50, "{decisions} decisions");
            // A score of the other match length is not its game.
            let other = if best_of == BestOf::One { BestOf::Three } else { BestOf::One };
            assert_eq!(optimum.action_at(&Score::new(other), 0, false, (0.0, 0.0)), None);
        }
    }
}

#[test]
fn with_fatigue_it_beats_the_point_optimum_on_the_same_seeds() {
    // A coarse grid (0.05), best of one, skill 0.90: the solve's estimate of the gain is about
    // one point of match-win; 100,000 paired matches put it within about 0.25 points.
    let solution = solve(&GameSpec::paper(0.9, BestOf::One, 0.05), Rounding::Interpolate, |_| true);
    let optimum = OptimumPolicy::new(&solution);
    let check = paired(&optimum, 100_000, 4242);
    assert!(
        check.gain - check.gain_half_width > 0.0,
        "gain {} ± {}",
        check.gain,
        check.gain_half_width
    );
    // Its rate is the solve's estimate up to the sampling and the coarse grid (about half a point).
    let off = (check.optimum.rate - solution.match_win()).abs();
    assert!(
        off < check.optimum.half_width + 0.01,
        "sampled {} against {}",
        check.optimum.rate,
        solution.match_win()
    );
    // The same point optimum, the same seeds: a policy played twice is the same.
    let again = paired(&optimum, 1_000, 4242);
    let first = paired(&optimum, 1_000, 4242);
    assert_eq!(
        (again.optimum.wins, again.point_optimum.wins),
        (first.optimum.wins, first.point_optimum.wins)
    );
}
