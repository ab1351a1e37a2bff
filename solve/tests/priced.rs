//! The priced point optimum (`tennis_solve::priced`) and the play of a policy that reads both
//! fatigues (`Agent::Decided`): such a policy holding a point policy's decisions is worth exactly
//! what that policy is; without fatigue every price is the point optimum; with fatigue a price of
//! 3 plays close to the game's optimum, far above the point optimum.

use tennis_sim::{BestOf, Player};
use tennis_solve::priced::priced_policy;
use tennis_solve::score_chain::ScoreChain;
use tennis_solve::{decisions, evaluate, point_optimum, solve, Agent, FatiguePolicy, GameSpec};
use tennis_solve::{PointModel, PointObjective, Rounding, ScoringProbabilities};

#[test]
fn a_decided_policy_holding_the_point_optimum_is_worth_what_it_is() {
    let spec = GameSpec::paper(0.9, BestOf::One, 0.25);
    let rule = point_optimum(0.9);
    let point = evaluate(&spec, Rounding::Interpolate, Agent::PointPolicy(&rule), |_| true);
    // One score of each kind (pressure, serving) gives that kind's decisions at every grid point.
    let chain = ScoreChain::new(BestOf::One);
    let of_kind = |pressure: bool, serving: bool| {
        (chain.playing().into_iter())
            .find(|&s| {
                let score = chain.score(s);
                score.is_pressure_point() == pressure
                    && (score.server() == Player::Agent) == serving
            })
            .expect("every kind of point is played")
    };
    let policy = FatiguePolicy {
        decisions: [false, true].map(|pressure| {
            [false, true].map(|serving| {
                let s = of_kind(pressure, serving);
                (0..spec.grid.count)
                    .map(|j| decisions(&point, Agent::PointPolicy(&rule), s, j))
                    .collect()
            })
        }),
    };
    let decided = evaluate(&spec, Rounding::Interpolate, Agent::Decided(&policy), |_| false);
    assert!(
        (decided.match_win() - point.match_win()).abs() < 1e-12,
        "{} against {}",
        decided.match_win(),
        point.match_win()
    );
}

#[test]
fn without_fatigue_any_price_plays_the_point_optimum() {
    let points = PointModel::solve(0.9, PointObjective::WinMaximising).point_win_probabilities();
    let expected = ScoringProbabilities::compute(&points, BestOf::One).match_win;
    let spec = GameSpec::fatigue_free(0.9, BestOf::One);
    for price in [0.0, 3.0] {
        let policy = priced_policy(&spec, price);
        let played = evaluate(&spec, Rounding::Interpolate, Agent::Decided(&policy), |_| false);
        assert!((played.match_win() - expected).abs() < 1e-12, "price {price}");
    }
}

#[test]
fn with_fatigue_a_price_of_3_plays_near_the_games_optimum() {
    let spec = GameSpec::paper(0.9, BestOf::One, 0.1);
    let optimum = solve(&spec, Rounding::Interpolate, |_| false).match_win();
    let rule = point_optimum(0.9);
    let point =
        evaluate(&spec, Rounding::Interpolate, Agent::PointPolicy(&rule), |_| false).match_win();
    let policy = priced_policy(&spec, 3.0);
    let priced =
        evaluate(&spec, Rounding::Interpolate, Agent::Decided(&policy), |_| false).match_win();
    // No play beats the optimum of the same (rounded) game; the price takes nearly all of the
    // point optimum's shortfall back (measured: 0.032 points short where it is 1.017).
    assert!(priced <= optimum + 1e-12, "{priced} above {optimum}");
    assert!(optimum - priced < 0.1 * (optimum - point), "{priced}: {optimum} {point}");
}
