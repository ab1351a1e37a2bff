//! The solver against brute force on a small game: a best-of-one match with coarse fatigue rules
//! under which the opponent's fatigue stays on a grid of 0.01 (so no rounding happens and the
//! bounds must meet), every state enumerated from the start with the simulator's own shot odds
//! (the fatigue difference passed in, not the solver's fatigue lines) and court, and solved by
//! plain value iteration over the explicit states. The solver's value at every score and both
//! fatigues at a point's start must equal the enumeration's.

use std::collections::HashMap;
use tennis_sim::court::{Court, Position};
use tennis_sim::{shot_odds, Action, BestOf, Phase, Player, ShotContext};
use tennis_solve::score_chain::ScoreChain;
use tennis_solve::{
    evaluate, point_optimum, solve, Agent, FatigueRules, GameSpec, OpponentGrid, Rounding,
};

type PointPolicy = dyn Fn(Phase, bool, u16, bool) -> Action + Sync;

/// Agent fatigue in units of 0.05 (cap 0.2), opponent's in units of 0.01 (cap 0.2): a shot costs
/// the opponent 0.05 + 0.01 * (the rally length after it), a point's end gives both back 0.05.
const AGENT_UNIT: f64 = 0.05;
const AGENT_STEPS: [usize; 10] = [1, 2, 1, 2, 1, 1, 2, 1, 2, 1];
const AGENT_CAP: usize = 4;
const OPPONENT_UNIT: f64 = 0.01;
const OPPONENT_CAP: usize = 20;
/// Past this rally length both players are capped and the odds no longer change.
const STATIONARY: u16 = 16;

fn coarse_rules() -> FatigueRules {
    FatigueRules {
        agent_unit: AGENT_UNIT,
        agent_steps: AGENT_STEPS,
        agent_recovery: 1,
        agent_cap: AGENT_CAP,
        opponent_intensity: 0.05,
        opponent_rally_coefficient: 0.2,
        opponent_recovery: 0.05,
        opponent_cap: 0.2,
    }
}

/// One state of the enumeration: the agent about to strike.
#[derive(Clone, Copy, PartialEq, Eq, Hash)]
struct Node {
    score: usize,
    agent: usize,
    opponent: usize,
    rally: u16,
    court: (u8, u8, u8),
}

fn court_key(court: Court) -> (u8, u8, u8) {
    (court.agent as u8, court.opponent as u8, court.depth as u8)
}

/// Where a shot leads: a successor node, or the match's end with the agent's win (1) or loss (0).
#[derive(Clone, Copy)]
enum Next {
    Node(usize),
    Over(f64),
}

/// An action, its (win, lose) odds and the three successors (won, lost, rally on).
type Move = (Action, f64, f64, [Next; 3]);

struct Enumeration {
    nodes: Vec<Node>,
    /// Per node, per action, its move.
    moves: Vec<Vec<Move>>,
}

fn enumerate(chain: &ScoreChain, skill: f64) -> (Enumeration, HashMap<Node, usize>) {
    let start =
        Node { score: 0, agent: 0, opponent: 0, rally: 0, court: court_key(Court::POINT_START) };
    let mut index = HashMap::from([(start, 0)]);
    let mut nodes = vec![start];
    let mut courts = vec![Court::POINT_START];
    let mut moves = Vec::new();
    let mut visit = |node: Node, court: Court, nodes: &mut Vec<Node>, courts: &mut Vec<Court>| {
        *index.entry(node).or_insert_with(|| {
            nodes.push(node);
            courts.push(court);
            nodes.len() - 1
        })
    };
    let mut k = 0;
    while k < nodes.len() {
        let (node, court) = (nodes[k], courts[k]);
        let score = chain.score(node.score);
        let [won, lost] = chain.successors(node.score).expect("only scores being played");
        let phase = Phase::of(node.rally, score.server() == Player::Agent);
        let context = ShotContext {
            skill,
            fatigue_difference: node.agent as f64 * AGENT_UNIT
                - node.opponent as f64 * OPPONENT_UNIT,
            pressure: score.is_pressure_point(),
            rally_length: node.rally,
            agent_at_net: court.agent == Position::Net,
            opponent_at_net: court.opponent == Position::Net,
            facing_deep: false,
        };
        let mut here = Vec::new();
        for &action in phase.actions() {
            let odds = shot_odds(action, &context);
            let agent = (node.agent + AGENT_STEPS[action.id()]).min(AGENT_CAP);
            let mut point_end =
                |next_score: usize, nodes: &mut Vec<Node>, courts: &mut Vec<Court>| {
                    if let Some(winner) = chain.score(next_score).winner() {
                        return Next::Over(f64::from(u8::from(winner == Player::Agent)));
                    }
                    let opponent = (node.opponent + 5).min(OPPONENT_CAP).saturating_sub(5);
                    let next = Node {
                        score: next_score,
                        agent: agent.saturating_sub(1),
                        opponent,
                        rally: 0,
                        court: court_key(Court::POINT_START),
                    };
                    Next::Node(visit(next, Court::POINT_START, nodes, courts))
                };
            let won_next = point_end(won, &mut nodes, &mut courts);
            let lost_next = point_end(lost, &mut nodes, &mut courts);
            let rally = node.rally + 1;
            let opponent = (node.opponent + 5 + usize::from(rally)).min(OPPONENT_CAP);
            let after = court.after(action);
            let on = Node {
                score: node.score,
                agent,
                opponent,
                rally: rally.min(STATIONARY),
                court: court_key(after),
            };
            if rally > STATIONARY {
                assert!(agent == AGENT_CAP && opponent == OPPONENT_CAP, "stationary only capped");
            }
            let on_next = Next::Node(visit(on, after, &mut nodes, &mut courts));
            here.push((action, odds.win, odds.lose, [won_next, lost_next, on_next]));
        }
        moves.push(here);
        k += 1;
    }
    (Enumeration { nodes, moves }, index)
}

/// Value iteration from 0, sweeping the nodes latest-found first, until nothing moves by 1e-14:
/// the best action's value, or with `policy` (of the point's state) the policy's.
fn values(enumeration: &Enumeration, chain: &ScoreChain, policy: Option<&PointPolicy>) -> Vec<f64> {
    let mut v = vec![0.0; enumeration.nodes.len()];
    let read = |v: &[f64], next: Next| match next {
        Next::Node(n) => v[n],
        Next::Over(x) => x,
    };
    for _ in 0..100_000 {
        let mut change: f64 = 0.0;
        for n in (0..v.len()).rev() {
            let node = enumeration.nodes[n];
            let score = chain.score(node.score);
            let phase = Phase::of(node.rally, score.server() == Player::Agent);
            let chosen = policy.map(|p| {
                let at_net = node.court.0 == Position::Net as u8;
                p(phase, score.is_pressure_point(), node.rally, at_net)
            });
            let best = enumeration.moves[n]
                .iter()
                .filter(|m| chosen.is_none_or(|a| a == m.0))
                .map(|&(_, w, l, [won, lost, on])| {
                    w * read(&v, won) + l * read(&v, lost) + (1.0 - w - l) * read(&v, on)
                })
                .fold(f64::NEG_INFINITY, f64::max);
            change = change.max((best - v[n]).abs());
            v[n] = best;
        }
        if change < 1e-14 {
            return v;
        }
    }
    panic!("value iteration did not converge");
}

/// The solution's value at every point start the enumeration reached equals the enumeration's.
fn assert_equal(solution: &tennis_solve::Solution, index: &HashMap<Node, usize>, brute: &[f64]) {
    assert_eq!(solution.monotone_breach.opponent, 0.0);
    let mut compared = 0;
    for (node, &n) in index {
        if node.rally == 0 {
            let solved = solution.value(node.score, node.opponent, node.agent).unwrap();
            assert!(
                (solved - brute[n]).abs() < 1e-10,
                "{:?} score {} fatigue ({}, {}): {solved} vs {}",
                solution.rounding,
                node.score,
                node.agent,
                node.opponent,
                brute[n]
            );
            compared += 1;
        }
    }
    assert!(compared > 1000, "{compared} point starts compared");
    assert!((solution.match_win() - brute[0]).abs() < 1e-10);
}

#[test]
fn the_solver_equals_brute_force_on_a_coarse_game() {
    let chain = ScoreChain::new(BestOf::One);
    for skill in [0.7, 1.0] {
        let (enumeration, index) = enumerate(&chain, skill);
        let best = values(&enumeration, &chain, None);
        let point_optimum = point_optimum(skill);
        let played = values(&enumeration, &chain, Some(&point_optimum));
        assert!(best[0] > played[0], "the point optimum is not the best play of this game");
        let spec = GameSpec {
            skill,
            best_of: BestOf::One,
            rules: coarse_rules(),
            grid: OpponentGrid::new(OPPONENT_UNIT, 0.2),
            tolerance: 1e-13,
        };
        for rounding in [Rounding::Down, Rounding::Up, Rounding::Interpolate] {
            assert_equal(&solve(&spec, rounding, |_| true), &index, &best);
            let agent = Agent::PointPolicy(&point_optimum);
            assert_equal(&evaluate(&spec, rounding, agent, |_| true), &index, &played);
        }
    }
}
