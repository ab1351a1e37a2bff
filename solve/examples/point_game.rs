//! The playing mode's exact figures (fatigue off, best of three): for each opponent skill, the
//! equilibrium's match-win and strategy, the best response to each style (its match-win, its
//! gain over the equilibrium, how it differs from the equilibrium's play), and the exploitability
//! of the random policy and of the paper-optimum's strategy (the oracle of the paper's rules
//! played from the agent's seat); then, sampled (4000 matches, fatigue off), what the adaptive
//! opponent takes from the paper-optimum's strategy against what the baseliner, whose table it
//! starts from, concedes. `cargo run --release -p tennis-solve --example point_game`.

use tennis_sim::*;
use tennis_solve::point_game::{style_side, uniform_side};
use tennis_solve::*;

/// The action an optimised side plays at the first rally shot from the baseline against a
/// baseline player, neutral ball, not a pressure point; and at the net.
fn rally_choices(game: &PointGame, striker: Player) -> (Action, Action, Action, Action) {
    let node = |shots, at_net, deep| PointNode {
        striker,
        server: striker,
        shots,
        striker_at_net: at_net,
        receiver_at_net: false,
        facing_deep: deep,
        pressure: false,
    };
    let serve = game.best_action(&node(0, false, false)).unwrap();
    let ret =
        game.best_action(&PointNode { server: striker.other(), ..node(0, false, false) }).unwrap();
    (
        serve,
        ret,
        game.best_action(&node(1, false, false)).unwrap(),
        game.best_action(&node(2, true, true)).unwrap(),
    )
}

/// The paper-optimum's strategy (its oracle, from the agent's seat) against `opponent`: match
/// wins over 4000 matches, fatigue off, and the half-width of a 95% interval.
fn sampled(opponent: Opponent, skill: f64) -> (f64, f64) {
    let matches = 4000;
    let config = MatchConfig { opponent, fatigue: false, ..MatchConfig::evaluation(skill) };
    let mut wins = 0;
    for k in 0..matches {
        let mut state = Match::new(config, 9_001_000 + k).expect("a valid configuration");
        play_out(&mut state, &mut OraclePolicy::new(skill)).expect("the oracle plays valid shots");
        wins += u32::from(state.stats().agent_won());
    }
    let p = f64::from(wins) / f64::from(matches as u32);
    (p, 1.96 * (p * (1.0 - p) / f64::from(matches as u32)).sqrt())
}

fn main() {
    for skill in [0.5, 0.7, 0.9] {
        let equilibrium = PointGame::solve(skill, Side::Optimise, Side::Optimise);
        let value = equilibrium.match_win(BestOf::Three);
        let (serve, ret, rally, net) = rally_choices(&equilibrium, Player::Agent);
        println!("skill {skill:.1}: equilibrium match-win {:.4} (points: {:?}); agent plays serve {serve}, return {ret}, baseline rally {rally}, at the net {net}", value, equilibrium.point_win_probabilities());
        let (serve, ret, rally, net) = rally_choices(&equilibrium, Player::Opponent);
        println!("  the equilibrium opponent: serve {serve}, return {ret}, baseline rally {rally}, at the net {net}");
        for style in Opponent::STYLES {
            let policy = style_side(style);
            let best = PointGame::solve(skill, Side::Optimise, Side::Fixed(&policy));
            let (serve, ret, rally, net) = rally_choices(&best, Player::Agent);
            println!("  best response to {style}: match-win {:.4} (+{:.4}); serve {serve}, return {ret}, baseline rally {rally}, at the net {net}", best.match_win(BestOf::Three), best.match_win(BestOf::Three) - value);
        }
        let random = PointGame::solve(skill, Side::Fixed(&uniform_side), Side::Optimise);
        println!(
            "  random play against its best response: {:.4}, exploitability {:.4}",
            random.match_win(BestOf::Three),
            value - random.match_win(BestOf::Three)
        );
        let paper = PointModel::solve(skill, PointObjective::WinMaximising);
        let paper_policy = |node: &PointNode| {
            let mut p = [0.0; ACTION_COUNT];
            let s = node.shots.min(decisions::STATIONARY_RALLY);
            p[paper.best_action(node.phase(), node.pressure, s, node.striker_at_net).id()] = 1.0;
            p
        };
        let exploited = PointGame::solve(skill, Side::Fixed(&paper_policy), Side::Optimise);
        println!(
            "  the paper-optimum's strategy against its best response: {:.4}, exploitability {:.4}",
            exploited.match_win(BestOf::Three),
            value - exploited.match_win(BestOf::Three)
        );
    }
    for skill in [0.5, 0.7] {
        let (baseliner, b) = sampled(Opponent::Baseliner, skill);
        let (adaptive, a) = sampled(Opponent::Adaptive, skill);
        println!("skill {skill:.1}, sampled: the paper-optimum's strategy wins {baseliner:.4} +- {b:.4} against the baseliner, {adaptive:.4} +- {a:.4} against the adaptive opponent: it takes {:.4}", baseliner - adaptive);
    }
}
