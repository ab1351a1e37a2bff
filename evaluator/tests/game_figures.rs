//! The game's optimum's figures: fatigue through a match from sampled records, and the shot map
//! and the first rally shot by the point's stake drawn from a player (here the fatigue-free
//! game's, whose shots are the point optimum's: flat wide, the block, the approach, never the
//! lob, whatever the fatigues).

use tennis_evaluator::figures::{
    fatigue_figure, pacing_by_score_figure, pacing_map_figure, rally_by_score,
};
use tennis_sim::BestOf;
use tennis_sim::{Phase, Player};
use tennis_solve::score_chain::ScoreChain;
use tennis_solve::{paired, point_optimum, solve, GameSpec, OptimumPolicy, Rounding, Sampled};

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

    // By the point's stake: every score in play, its first rally shot the point optimum's over the
    // whole fatigue plane, each stake in (0, 1].
    let chain = ScoreChain::new(BestOf::Three);
    let by_score = rally_by_score(&player);
    let playing = chain.playing();
    assert_eq!(by_score.len(), playing.len());
    let point_optimum = point_optimum(skill);
    for (row, &i) in by_score.iter().zip(&playing) {
        let score = chain.score(i);
        let serving = score.server() == Player::Agent;
        let shot = point_optimum(Phase::of(1, serving), score.is_pressure_point(), 1, false);
        assert_eq!(row.shares[shot.id()], 1.0, "score {i}");
        assert_eq!(row.agent_serving, serving);
        assert!(row.stake > 0.0 && row.stake <= 1.0, "score {i}: {}", row.stake);
    }
    let figure = pacing_by_score_figure(&player).unwrap();
    for caption in ["the agent serving", "the agent returning", "approach", "neutral", "lob"] {
        assert!(figure.svg.contains(caption), "{caption}");
    }
}
