//! With fatigue off the game's solve is the point model's: the same match-win at the start and
//! at every score as the oracle's point probabilities carried through the scoring chain, and the
//! point optimum's play evaluated is worth exactly as much; its shot is the best in every state.

use tennis_sim::score::Score;
use tennis_sim::Phase;
use tennis_sim::{BestOf, Player};
use tennis_solve::score_chain::ScoreChain;
use tennis_solve::{decisions, evaluate, point_optimum, solve, Agent, GameSpec, Rounding};
use tennis_solve::{PointModel, PointObjective, ScoringProbabilities};

#[test]
fn without_fatigue_the_game_is_the_point_model_at_every_score() {
    for best_of in [BestOf::One, BestOf::Three] {
        for skill in [0.5, 0.7, 0.9, 1.0] {
            let points =
                PointModel::solve(skill, PointObjective::WinMaximising).point_win_probabilities();
            let expected = ScoringProbabilities::compute(&points, best_of).match_win;
            let point_optimum = point_optimum(skill);
            for rounding in [Rounding::Down, Rounding::Up, Rounding::Interpolate] {
                let solution = solve(&GameSpec::fatigue_free(skill, best_of), rounding, |_| true);
                assert!(
                    (solution.match_win() - expected).abs() < 1e-12,
                    "{best_of:?} {skill} {rounding:?}: {} against {expected}",
                    solution.match_win()
                );
                // The point optimum played is the optimum here.
                let spec = GameSpec::fatigue_free(skill, best_of);
                let played =
                    evaluate(&spec, rounding, Agent::PointPolicy(&point_optimum), |_| false);
                assert!((played.match_win() - expected).abs() < 1e-12);
                // Every score, against the chain's sweeps over the same point probabilities.
                let chain = ScoreChain::new(best_of);
                let point = chain.point_wins(&points);
                // The best shot in every state of the point is the point optimum's.
                if best_of == BestOf::One && rounding == Rounding::Down {
                    for s in [0, 1, chain.after_points_won(3)] {
                        let score = chain.score(s);
                        let map = decisions(&solution, Agent::Optimum, s, 0);
                        for rally in 0..tennis_sim::decisions::STATIONARY_RALLY {
                            for at_net in [false, true].into_iter().filter(|&n| !n || rally >= 2) {
                                let phase = Phase::of(rally, score.server() == Player::Agent);
                                let pressure = score.is_pressure_point();
                                let expected = point_optimum(phase, pressure, rally, at_net);
                                assert_eq!(
                                    map.action(rally, at_net, 0),
                                    Some(expected),
                                    "{s} {rally}"
                                );
                            }
                        }
                    }
                }
                let wins = chain.match_wins(&point);
                for (s, win) in wins.iter().enumerate() {
                    let value = solution.value(s, 0, 0).expect("kept");
                    assert!((value - win).abs() < 1e-11, "score {s}: {value} against {win}");
                }
            }
        }
    }
}

/// A point's stake (its match-win won less lost): the match points' is all that losing leaves,
/// a break point down is worth more than a game point up, and every score's match-win is its
/// point's odds times the stake over what losing leaves.
#[test]
fn a_points_stake_is_what_winning_it_adds_to_losing_it() {
    let points = PointModel::solve(0.9, PointObjective::WinMaximising).point_win_probabilities();
    let chain = ScoreChain::new(BestOf::One);
    let (point, win) = {
        let point = chain.point_wins(&points);
        let win = chain.match_wins(&point);
        (point, win)
    };
    let stakes = chain.stakes(&win);
    let at = |points: [u16; 2], games: [u8; 2], server: Player| {
        let score = Score::at(BestOf::One, points, games, [0, 0], server);
        chain.index_of(&score).expect("a score of the chain")
    };
    // 40-0 serving at 5-1 (the seventh game is the agent's): winning the point wins the match.
    let match_point = at([3, 0], [5, 1], Player::Agent);
    let [_, lost] = chain.successors(match_point).expect("in play");
    assert!((stakes[match_point] - (1.0 - win[lost])).abs() < 1e-12);
    // Serving the first game: 30-40 (a break point down) against 40-0 (a game point up).
    let (break_point, game_point) =
        (at([2, 3], [0, 0], Player::Agent), at([3, 0], [0, 0], Player::Agent));
    assert!(stakes[break_point] > 2.0 * stakes[game_point], "{stakes:?}");
    for i in chain.playing() {
        let [_, lost] = chain.successors(i).expect("in play");
        assert!((win[i] - win[lost] - point[i] * stakes[i]).abs() < 1e-12, "score {i}");
        assert!(stakes[i] > 0.0 && stakes[i] <= 1.0, "score {i}: {}", stakes[i]);
    }
}
