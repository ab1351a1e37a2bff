//! The game's optimum's figures: fatigue through a match from sampled records, and the shot map
//! drawn from a player (here the fatigue-free game's, whose shots are the point optimum's: flat
//! wide, the block, the approach, never the lob).

use tennis_evaluator::figures::{fatigue_figure, pacing_map_figure};
use tennis_sim::BestOf;
use tennis_solve::{paired, solve, GameSpec, OptimumPolicy, Rounding, Sampled};

#[test]
fn the_games_figures_draw_what_they_are_given() {
    let skill = 0.9;
    let solution =
        solve(&GameSpec::fatigue_free(skill, BestOf::Three), Rounding::Interpolate, |_| true);
    let player = OptimumPolicy::new(&solution);
    let sampled = Sampled {
        best_of: BestOf::Three,
        skill,
        spacing: 1.0,
        seed: 5,
        estimate: player.estimate(),
        runs: player.runs(),
        solve_seconds: 0.0,
        play_seconds: 0.0,
        threads: 1,
        paired: paired(&player, 200, 5),
    };
    // The same play on the same seeds: no gain, and both profiles start fresh.
    assert_eq!(sampled.paired.gain, 0.0);
    assert_eq!(sampled.paired.optimum.fatigue_profile[0], (0.0, 0.0, 200));
    let figure = fatigue_figure(std::slice::from_ref(&sampled)).unwrap();
    assert!(figure.svg.contains("skill 0.90, best of 3"), "{}", &figure.svg[..400]);
    // (The SVG escapes apostrophes.)
    for name in ["agent, the game", "agent, the point optimum", "opponent against it (dashed)"] {
        assert!(figure.svg.contains(name), "{name}");
    }
    assert!(fatigue_figure(&[]).is_err());
    assert!(fatigue_figure(&vec![sampled; 5]).is_err());

    let map = pacing_map_figure(&player).unwrap();
    for shot in ["flat wide", "block", "approach"] {
        assert!(map.svg.contains(shot), "{shot}");
    }
    assert!(!map.svg.contains("lob"));
}
