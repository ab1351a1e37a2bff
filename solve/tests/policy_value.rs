//! The exact value of a policy that reads observations: the optimum's is the scoring chain's
//! (zero gap), and a policy that changes its play with the score wins as many sampled matches as
//! its exact value says, within 4.5 standard errors.

use tennis_sim::*;
use tennis_solve::*;

/// The optimum, reading the decision off the observation.
struct Optimum(PointModel);

impl ObservationPolicy for Optimum {
    fn choose(&mut self, observations: &[Observation]) -> Vec<Action> {
        observations
            .iter()
            .map(|o| {
                let (phase, state) = decision_of(o).unwrap();
                self.0.best_action(phase, state.pressure, state.rally_length, state.agent_at_net)
            })
            .collect()
    }
}

/// A policy that plays by the score and the court: kick serves when behind in games, an
/// aggressive return on pressure points, the net from a deep ball, a lob at the net when the
/// opponent has 30 or more, else the phase's first action.
fn by_the_score(o: &[f32]) -> Action {
    let (phase, _) = decision_of(o).unwrap();
    let at = |feature: Feature| feature.of(o);
    match phase {
        Phase::Serve if at(Feature::AgentGames) < at(Feature::OpponentGames) => {
            Action::ServeKickBody
        }
        Phase::Return if at(Feature::AgentPoints) >= 3.0 && at(Feature::OpponentPoints) >= 3.0 => {
            Action::ReturnAggressive
        }
        Phase::Rally if at(Feature::AgentPosition) == 2.0 && at(Feature::OpponentPoints) >= 2.0 => {
            Action::DefensiveLob
        }
        Phase::Rally if at(Feature::BallDepth) == 2.0 => Action::ApproachNet,
        phase => phase.actions()[0],
    }
}

struct ByTheScore;

impl ObservationPolicy for ByTheScore {
    fn choose(&mut self, observations: &[Observation]) -> Vec<Action> {
        observations.iter().map(|o| by_the_score(o)).collect()
    }
}

impl Policy for ByTheScore {
    fn select_action(&mut self, state: &Match) -> Action {
        by_the_score(&state.observation())
    }
}

#[test]
fn the_optimum_has_the_scoring_chains_value() {
    for best_of in [BestOf::One, BestOf::Three] {
        for skill in [0.5, 0.9, 1.0] {
            let model = PointModel::solve(skill, PointObjective::WinMaximising);
            let table = PolicyTable::build(&mut Optimum(model.clone()), best_of, 1.0).unwrap();
            let value = table.value(skill);
            let points = model.point_win_probabilities();
            let chain = ScoringProbabilities::compute(&points, best_of).match_win;
            assert!((value.match_win - chain).abs() < 1e-10, "{best_of:?} {skill}: {value:?}");
            assert!((value.serve_point - points.serve[0]).abs() < 1e-12);
            assert!((value.return_point - points.ret[0]).abs() < 1e-12);
            assert_eq!(value.fatigue, 1.0);
        }
    }
}

#[test]
fn a_policy_that_plays_by_the_score_wins_what_its_exact_value_says() {
    let table = PolicyTable::build(&mut ByTheScore, BestOf::Three, 0.0).unwrap();
    for skill in [0.7, 0.9] {
        let exact = table.value(skill).match_win;
        let matches = 20_000u64;
        let config = MatchConfig { fatigue: false, ..MatchConfig::evaluation(skill) };
        let mut won = 0u64;
        for seed in 0..matches {
            let mut state = Match::new(config, derive_seed(&[77, seed])).unwrap();
            play_out(&mut state, &mut ByTheScore).unwrap();
            won += u64::from(state.stats().winner == Some(Player::Agent));
        }
        let rate = won as f64 / matches as f64;
        let standard_error = (exact * (1.0 - exact) / matches as f64).sqrt();
        assert!(
            (rate - exact).abs() < 4.5 * standard_error,
            "skill {skill}: sampled {rate}, exact {exact} (se {standard_error})"
        );
        // It plays worse than the optimum and better than nothing.
        let optimum = optimum_match_win(skill);
        assert!(exact < optimum && exact > 0.0, "{exact} vs the optimum's {optimum}");
    }
}

/// The optimum's exact match-win, for comparison.
fn optimum_match_win(skill: f64) -> f64 {
    let points = PointModel::solve(skill, PointObjective::WinMaximising).point_win_probabilities();
    ScoringProbabilities::compute(&points, BestOf::Three).match_win
}

#[test]
fn a_policy_that_chooses_an_invalid_action_is_refused() {
    struct AlwaysLob;
    impl ObservationPolicy for AlwaysLob {
        fn choose(&mut self, observations: &[Observation]) -> Vec<Action> {
            vec![Action::DefensiveLob; observations.len()]
        }
    }
    let refused = PolicyTable::build(&mut AlwaysLob, BestOf::One, 1.0).err().unwrap();
    assert!(matches!(refused, PolicyValueError::InvalidAction { .. }), "{refused}");
}
