//! The playing mode's exact point game against Monte Carlo play (fatigue off, within 4.5 standard
//! errors): the best response to each style, the equilibrium with both sides playing it, and the
//! random policy against its own best response; and the exact relations between them (the best
//! response to a style is worth at least the equilibrium, the equilibrium's own policy cannot be
//! exploited, random play can).

use tennis_sim::*;
use tennis_solve::point_game::{style_side, uniform_side};
use tennis_solve::*;

const MATCHES: u64 = 3000;

fn config(opponent: Opponent, skill: f64) -> MatchConfig {
    MatchConfig { opponent, fatigue: false, ..MatchConfig::evaluation(skill) }
}

/// Sampled serve and return point-win rates and match wins of `agent` against the opponent,
/// chosen by the style (`against: None`) or by `against`.
fn sample(
    opponent: Opponent,
    skill: f64,
    agent: &mut impl Policy,
    mut against: Option<&mut dyn OpponentPolicy>,
) -> (PointTally, PointTally, PointTally) {
    let (mut serve, mut ret, mut wins) =
        (PointTally::default(), PointTally::default(), PointTally::default());
    for k in 0..MATCHES {
        let mut state = Match::new(config(opponent, skill), 77_000 + k).unwrap();
        while !state.is_over() {
            let action = agent.select_action(&state);
            match against.as_deref_mut() {
                Some(policy) => state.step_against(action, policy).unwrap(),
                None => state.step(action).unwrap(),
            };
        }
        serve.add(&state.stats().serve_points.total());
        ret.add(&state.stats().return_points.total());
        wins.record(state.stats().agent_won());
    }
    (serve, ret, wins)
}

/// The exact serve and return point-win (pressure and not, weighted as played) and match-win
/// against the sampled ones.
fn agrees(game: &PointGame, sampled: (PointTally, PointTally, PointTally), what: &str) {
    let exact = game.point_win_probabilities();
    let (serve, ret, wins) = sampled;
    let check = |tally: &PointTally, p: f64, name: &str| {
        let n = tally.played as f64;
        let se = (p * (1.0 - p) / n).sqrt();
        assert!(
            (tally.rate() - p).abs() < 4.5 * se,
            "{what}, {name}: sampled {} exact {p}",
            tally.rate()
        );
    };
    // Pressure points are a few percent of all: the normal points' value is checked at its own
    // precision, the mixture within its spread.
    let mix = |normal: f64, pressure: f64| (normal.min(pressure), normal.max(pressure));
    let (low, high) = mix(exact.serve[0], exact.serve[1]);
    assert!(serve.rate() > low - 0.01 && serve.rate() < high + 0.01, "{what} serve");
    let (low, high) = mix(exact.ret[0], exact.ret[1]);
    assert!(ret.rate() > low - 0.01 && ret.rate() < high + 0.01, "{what} return");
    check(&wins, game.match_win(BestOf::Three), "match-win");
}

#[test]
fn the_best_response_to_each_style_wins_what_it_says() {
    for style in Opponent::STYLES {
        for skill in [0.5, 0.9] {
            let policy = style_side(style);
            let mut best = PointGame::solve(skill, Side::Optimise, Side::Fixed(&policy));
            let exact = best.clone();
            agrees(&exact, sample(style, skill, &mut best, None), &format!("{style} at {skill}"));
            // The best response to a style is worth at least the equilibrium.
            let equilibrium = PointGame::solve(skill, Side::Optimise, Side::Optimise);
            assert!(exact.match_win(BestOf::Three) >= equilibrium.match_win(BestOf::Three) - 1e-12);
        }
    }
}

#[test]
fn the_equilibrium_played_on_both_sides_wins_what_it_says() {
    let skill = 0.7;
    let equilibrium = PointGame::solve(skill, Side::Optimise, Side::Optimise);
    let (mut agent, mut opponent) = (equilibrium.clone(), equilibrium.clone());
    agrees(
        &equilibrium,
        sample(Opponent::External, skill, &mut agent, Some(&mut opponent)),
        "the equilibrium",
    );
}

#[test]
fn exploitability_is_zero_for_the_equilibrium_and_positive_for_random_play() {
    let skill = 0.7;
    let equilibrium = PointGame::solve(skill, Side::Optimise, Side::Optimise);
    let value = equilibrium.match_win(BestOf::Three);
    // The equilibrium's own agent policy against the opponent's best response to it.
    let own = |node: &PointNode| {
        let mut p = [0.0; ACTION_COUNT];
        p[equilibrium.best_action(node).unwrap().id()] = 1.0;
        p
    };
    let exploited = PointGame::solve(skill, Side::Fixed(&own), Side::Optimise);
    assert!((exploited.match_win(BestOf::Three) - value).abs() < 1e-12);
    // Random play against its best response: worth less, and sampled play agrees.
    let punished = PointGame::solve(skill, Side::Fixed(&uniform_side), Side::Optimise);
    let exploitability = value - punished.match_win(BestOf::Three);
    assert!(exploitability > 0.05, "{exploitability}");
    let mut opponent = punished.clone();
    agrees(
        &punished,
        sample(Opponent::External, skill, &mut RandomPolicy::new(5), Some(&mut opponent)),
        "random against its best response",
    );
}

#[test]
fn an_external_opponent_needs_a_policy() {
    let mut state = Match::new(config(Opponent::External, 0.5), 1).unwrap();
    assert_eq!(state.step(Action::ServeFlatT), Err(StepError::NoOpponentPolicy));
}

#[test]
fn every_point_reached_ends_once() {
    // Four points, one of each kind: the mass that leaves the rally at each node sums to four.
    let skill = 0.7;
    let style = style_side(Opponent::NetRusher);
    let visits = point_game::Visits::of(skill, &uniform_side, &style);
    let mut ended = 0.0;
    for node in PointNode::agent_nodes().iter().chain(&PointNode::opponent_nodes()) {
        let policy: [f64; ACTION_COUNT] =
            if node.striker == Player::Agent { uniform_side(node) } else { style(node) };
        for &action in node.phase().actions() {
            let odds = point_game::shot_odds_at(skill, node, action);
            ended += visits.at(node) * policy[action.id()] * (1.0 - odds.carry_on());
        }
    }
    assert!((ended - 4.0).abs() < 1e-9, "{ended}");
}
