//! The playing mode's exact standing at every score (`PlayingTable`): a policy that ignores the
//! score has the one-table standing of the point game exactly; one that plays by the score wins as
//! many sampled matches against each style as its exact value says (fatigue off, within 4.5
//! standard errors); and its best response takes at least what any style does.

use tennis_sim::*;
use tennis_solve::point_game::{style_side, table_side, Standing};
use tennis_solve::*;

const MATCHES: u64 = 3000;

/// Plays by the court only: a flat serve to the T, a block, the net from the baseline when the
/// opponent stays back, a lob over an opponent at the net, else a neutral ball.
fn by_the_court(o: &[f32]) -> Action {
    let (phase, _) = decision_of(o).unwrap();
    match phase {
        Phase::Serve => Action::ServeFlatT,
        Phase::Return => Action::ReturnBlock,
        Phase::Rally if Feature::OpponentPosition.of(o) == 2.0 => Action::DefensiveLob,
        Phase::Rally if Feature::AgentPosition.of(o) != 2.0 => Action::ApproachNet,
        Phase::Rally => Action::RallyNeutral,
    }
}

/// Plays by the score as well: a kick serve when behind in games, an aggressive return on
/// pressure points, the net only when ahead in points, else as `by_the_court`.
fn by_the_score(o: &[f32]) -> Action {
    let (phase, _) = decision_of(o).unwrap();
    let at = |feature: Feature| feature.of(o);
    let behind_in_games = at(Feature::AgentGames) < at(Feature::OpponentGames);
    let pressure = at(Feature::AgentPoints).min(at(Feature::OpponentPoints)) >= 3.0;
    let not_ahead = at(Feature::AgentPoints) <= at(Feature::OpponentPoints);
    let back = at(Feature::AgentPosition) != 2.0;
    if phase == Phase::Serve && behind_in_games {
        Action::ServeKickBody
    } else if phase == Phase::Return && pressure {
        Action::ReturnAggressive
    } else if phase == Phase::Rally && back && not_ahead {
        Action::RallyNeutral
    } else {
        by_the_court(o)
    }
}

struct Reads(fn(&[f32]) -> Action);

impl ObservationPolicy for Reads {
    fn choose(&mut self, observations: &[Observation]) -> Vec<Action> {
        observations.iter().map(|o| (self.0)(o)).collect()
    }
}

impl Policy for Reads {
    fn select_action(&mut self, state: &Match) -> Action {
        (self.0)(&state.observation())
    }
}

#[test]
fn a_policy_that_ignores_the_score_has_the_point_games_standing() {
    let table = PlayingTable::build(&mut Reads(by_the_court), BestOf::Three, 1.0).unwrap();
    // One table per server and pressure: the score changes nothing else.
    assert_eq!(table.distinct_tables(), 4);
    let nodes: Vec<Action> =
        PointNode::agent_nodes().iter().map(|n| by_the_court(&n.observation(1.0))).collect();
    let side = table_side(&nodes).unwrap();
    for skill in [0.5, 0.9] {
        let every_score = table.standing(skill);
        let one_score = Standing::of(&side, skill, BestOf::Three);
        assert!(
            (every_score.against_best_response - one_score.against_best_response).abs() < 1e-12
        );
        for (style, value) in &one_score.against_styles {
            assert!((every_score.against_styles[style] - value).abs() < 1e-12, "{style}");
        }
    }
}

#[test]
fn a_policy_that_plays_by_the_score_wins_what_its_exact_value_says() {
    let skill = 0.5;
    let table = PlayingTable::build(&mut Reads(by_the_score), BestOf::Three, 0.0).unwrap();
    assert!(table.distinct_tables() > 4, "its play changes with the score");
    let standing = table.standing(skill);
    for style in [Opponent::Baseliner, Opponent::NetRusher] {
        let exact = table.match_win(skill, Side::Fixed(&style_side(style)));
        assert_eq!(exact, standing.against_styles[style.name()]);
        let mut wins = PointTally::default();
        for k in 0..MATCHES {
            let config =
                MatchConfig { opponent: style, fatigue: false, ..MatchConfig::evaluation(skill) };
            let mut state = Match::new(config, 91_000 + k).unwrap();
            let mut policy = Reads(by_the_score);
            while !state.is_over() {
                state.step(policy.select_action(&state)).unwrap();
            }
            wins.record(state.stats().agent_won());
        }
        let se = (exact * (1.0 - exact) / MATCHES as f64).sqrt();
        assert!(
            (wins.rate() - exact).abs() < 4.5 * se,
            "{style}: sampled {} exact {exact}",
            wins.rate()
        );
        // Its best response takes at least what the style does.
        assert!(standing.against_best_response <= exact + 1e-12);
    }
    assert!(standing.exploitability > 0.0);
}

#[test]
fn answers_of_the_wrong_count_or_phase_are_refused() {
    let asked = PlayingTable::observations(BestOf::One, 1.0).len();
    let refused = PlayingTable::from_choices(BestOf::One, &vec![Action::ServeFlatT; asked - 1]);
    assert!(matches!(refused, Err(PolicyValueError::WrongCount { .. })));
    let refused = PlayingTable::from_choices(BestOf::One, &vec![Action::ServeFlatT; asked]);
    assert!(matches!(refused, Err(PolicyValueError::InvalidAction { .. })));
}
