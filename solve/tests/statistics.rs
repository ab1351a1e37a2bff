//! Statistical tests: sampled frequencies against the probabilities the model computes. Every
//! test uses fixed seeds and enough samples for the stated tolerance of 4.5 standard errors (a
//! false alarm about once in 150,000 runs if the code were right but the seeds unlucky).

use tennis_sim::*;
use tennis_solve::*;

const Z_TOLERANCE: f64 = 4.5;

/// Asserts that `observed` successes in `trials` fit probability `expected`.
fn assert_binomial(what: &str, observed: u64, trials: u64, expected: f64) {
    assert!(trials > 1000, "{what}: only {trials} trials");
    let se = (expected * (1.0 - expected) / trials as f64).sqrt();
    let rate = observed as f64 / trials as f64;
    let z = (rate - expected) / se.max(1e-12);
    assert!(
        z.abs() < Z_TOLERANCE,
        "{what}: sampled {rate:.5} over {trials}, expected {expected:.5} (z = {z:.2})"
    );
}

/// Every shot's outcome, over many random matches with fatigue on (so contexts vary), is drawn
/// with the probabilities `shot_odds` gives for the state the shot is played in.
#[test]
fn shot_outcomes_follow_the_computed_odds() {
    #[derive(Default, Clone, Copy)]
    struct Tally {
        shots: u64,
        wins: u64,
        losses: u64,
        expected_wins: f64,
        win_variance: f64,
        expected_losses: f64,
        loss_variance: f64,
    }
    let mut tallies = [Tally::default(); ACTION_COUNT];
    for seed in 0..4000 {
        let skill = [0.3, 0.5, 0.7, 0.9][seed as usize % 4];
        let mut state = Match::new(MatchConfig::training(skill), seed).unwrap();
        let mut policy = RandomPolicy::new(seed ^ 0xabcdef);
        while !state.is_over() {
            let action = policy.select_action(&state);
            let odds = shot_odds(action, &state.shot_context());
            let outcome = state.step(action).unwrap();
            let t = &mut tallies[action.id()];
            t.shots += 1;
            t.expected_wins += odds.win;
            t.win_variance += odds.win * (1.0 - odds.win);
            t.expected_losses += odds.lose;
            t.loss_variance += odds.lose * (1.0 - odds.lose);
            match outcome.point_winner {
                Some(Player::Agent) => t.wins += 1,
                Some(Player::Opponent) => t.losses += 1,
                None => {}
            }
        }
    }
    for action in Action::ALL {
        let t = tallies[action.id()];
        assert!(t.shots > 20_000, "{action}: {} shots", t.shots);
        let z_win = (t.wins as f64 - t.expected_wins) / t.win_variance.sqrt();
        let z_loss = (t.losses as f64 - t.expected_losses) / t.loss_variance.sqrt();
        assert!(z_win.abs() < Z_TOLERANCE, "{action}: wins z = {z_win:.2}");
        assert!(z_loss.abs() < Z_TOLERANCE, "{action}: losses z = {z_loss:.2}");
    }
}

#[derive(Default)]
struct Totals {
    matches: u64,
    wins: u64,
    first_sets: u64,
    serve: PointSplit,
    ret: PointSplit,
    service_games: PointTally,
    return_games: PointTally,
}

fn simulate(skill: f64, matches: u64, mut policy: impl Policy) -> Totals {
    let config = MatchConfig { fatigue: false, ..MatchConfig::evaluation(skill) };
    let mut totals = Totals::default();
    for seed in 0..matches {
        let mut state = Match::new(config, seed + 1_000_000).unwrap();
        play_out(&mut state, &mut policy).unwrap();
        let stats = state.into_stats();
        assert!(!stats.truncated);
        totals.matches += 1;
        totals.wins += u64::from(stats.agent_won());
        totals.first_sets += u64::from(stats.sets[0][0] > stats.sets[0][1]);
        totals.serve.add(&stats.serve_points);
        totals.ret.add(&stats.return_points);
        totals.service_games.add(&stats.service_games);
        totals.return_games.add(&stats.return_games);
    }
    totals
}

/// With fatigue off the point is exactly the solved Markov decision process: sampled point, game,
/// set and match win rates agree with the dynamic programme and the scoring chain.
fn assert_matches_analytic(skill: f64, objective: PointObjective, totals: &Totals) {
    let model = PointModel::solve(skill, objective);
    let points = model.point_win_probabilities();
    let chain = ScoringProbabilities::compute(&points, BestOf::Three);
    let at = |what: &str| format!("{objective:?} at skill {skill}: {what}");
    let pairs = [
        ("serve, normal points", &totals.serve.normal, points.serve[0]),
        ("serve, pressure points", &totals.serve.pressure, points.serve[1]),
        ("return, normal points", &totals.ret.normal, points.ret[0]),
        ("return, pressure points", &totals.ret.pressure, points.ret[1]),
        ("service games", &totals.service_games, chain.game_on_serve),
        ("return games", &totals.return_games, chain.game_on_return),
    ];
    for (what, tally, expected) in pairs {
        assert_binomial(&at(what), tally.won, tally.played, expected);
    }
    assert_binomial(&at("first set"), totals.first_sets, totals.matches, chain.set_serving_first);
    assert_binomial(&at("match"), totals.wins, totals.matches, chain.match_win);
}

#[test]
fn oracle_agrees_with_its_analytic_probabilities() {
    for skill in [0.9, 1.0] {
        let totals = simulate(skill, 20_000, OraclePolicy::new(skill));
        assert_matches_analytic(skill, PointObjective::WinMaximising, &totals);
    }
}

#[test]
fn random_policy_agrees_with_its_exact_evaluation() {
    for skill in [0.8, 1.0] {
        let totals = simulate(skill, 20_000, RandomPolicy::new(skill.to_bits()));
        assert_matches_analytic(skill, PointObjective::UniformRandom, &totals);
    }
}

#[test]
fn the_oracle_is_never_worse_than_random() {
    for skill in [0.0, 0.35, 0.5, 0.75, 1.0] {
        let best =
            PointModel::solve(skill, PointObjective::WinMaximising).point_win_probabilities();
        let random =
            PointModel::solve(skill, PointObjective::UniformRandom).point_win_probabilities();
        for p in 0..2 {
            assert!(best.serve[p] > random.serve[p] && best.ret[p] > random.ret[p]);
        }
        let best_match = ScoringProbabilities::compute(&best, BestOf::Three).match_win;
        let random_match = ScoringProbabilities::compute(&random, BestOf::Three).match_win;
        assert!(best_match >= random_match, "skill {skill}: {best_match} < {random_match}");
    }
}

/// Closed forms of the scoring chain at hand-checkable points.
#[test]
fn scoring_chain_closed_forms() {
    let even = PointWinProbabilities { serve: [0.5; 2], ret: [0.5; 2] };
    let chain = ScoringProbabilities::compute(&even, BestOf::Three);
    for p in [
        chain.game_on_serve,
        chain.game_on_return,
        chain.tiebreak_serving_first,
        chain.set_serving_first,
        chain.match_win,
    ] {
        assert!((p - 0.5).abs() < 1e-12, "a fair coin wins half of everything: {p}");
    }
    // A game at p = 0.6 throughout: the textbook value 0.735729...
    let p = 0.6f64;
    let q = 1.0 - p;
    let deuce = p * p / (p * p + q * q);
    let textbook =
        p.powi(4) * (1.0 + 4.0 * q + 10.0 * q * q) + 20.0 * p.powi(3) * q.powi(3) * deuce;
    let sixty = PointWinProbabilities { serve: [p; 2], ret: [0.5; 2] };
    let chain = ScoringProbabilities::compute(&sixty, BestOf::Three);
    assert!((chain.game_on_serve - textbook).abs() < 1e-12);
    assert!((chain.game_on_serve - 0.735729).abs() < 1e-6);
    // Best of one is the first set.
    let one = ScoringProbabilities::compute(&sixty, BestOf::One);
    assert!((one.match_win - one.set_serving_first).abs() < 1e-12);
}
