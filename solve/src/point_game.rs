//! The playing mode's point game, solved exactly (fatigue-free, as the oracle's point model): both
//! players strike in turn, so a point is a game of alternating moves with perfect information.
//! Each side either optimises (the agent maximises its point-win probability, the opponent
//! minimises it) or plays a fixed stochastic policy. Agent optimising against a fixed opponent:
//! the best response to it; both optimising: the equilibrium (max and min); a fixed agent against
//! the optimising opponent: what that agent is worth against its own best response, so its
//! exploitability is the equilibrium's value minus that. Values are found by value iteration over
//! the point's states (the rally's stationary tail makes the states a cycle); the match follows by
//! the scoring chain, as for the oracle.

use crate::oracle::{PointWinProbabilities, ScoringProbabilities};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use tennis_sim::action::{Action, Phase, ACTION_COUNT};
use tennis_sim::court::{BallDepth, Court, Position};
use tennis_sim::decisions::STATIONARY_RALLY;
use tennis_sim::observation::{Feature, Observation, OBSERVATION_SIZE};
use tennis_sim::opponent::Opponent;
use tennis_sim::policy::Policy;
use tennis_sim::rules::AGENT_SKILL;
use tennis_sim::rules::PRESSURE_POINTS;
use tennis_sim::score::{BestOf, Player, Score};
use tennis_sim::shot::{shot_odds_with_opponent, striker_factors, ShotContext, ShotOdds};
use tennis_sim::tennis_match::{score_view, Match, OpponentPolicy};

/// A state of the point where `striker` is about to play: who serves the point, the striker's
/// own shots so far (capped where the odds stop changing), both positions, the depth the striker
/// faces, pressure.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct PointNode {
    pub striker: Player,
    pub server: Player,
    pub shots: u16,
    pub striker_at_net: bool,
    pub receiver_at_net: bool,
    pub facing_deep: bool,
    pub pressure: bool,
}

impl PointNode {
    /// The striker's phase: the serve or the return as its first shot, the rally after.
    pub fn phase(&self) -> Phase {
        Phase::of(self.shots, self.striker == self.server)
    }

    /// The node of the agent's next decision in a playing-mode match.
    pub fn of_match(state: &Match) -> PointNode {
        PointNode {
            striker: Player::Agent,
            server: if state.agent_serving() { Player::Agent } else { Player::Opponent },
            shots: state.rally_length().min(STATIONARY_RALLY),
            striker_at_net: state.agent_position() == Position::Net,
            receiver_at_net: state.opponent_position() == Position::Net,
            facing_deep: state.ball_depth() == BallDepth::Deep,
            pressure: state.is_pressure_point(),
        }
    }

    /// The node of the opponent's shot in a playing-mode match, with the opponent to strike.
    pub fn opponent_of_match(state: &Match) -> PointNode {
        PointNode {
            striker: Player::Opponent,
            server: if state.agent_serving() { Player::Agent } else { Player::Opponent },
            shots: state.opponent_shots().min(STATIONARY_RALLY),
            striker_at_net: state.opponent_position() == Position::Net,
            receiver_at_net: state.agent_position() == Position::Net,
            facing_deep: state.ball_depth() == BallDepth::Deep,
            pressure: state.is_pressure_point(),
        }
    }

    /// The start of a point `server` serves, on a pressure point or not.
    pub fn point_start(server: Player, pressure: bool) -> PointNode {
        PointNode {
            striker: server,
            server,
            shots: 0,
            striker_at_net: false,
            receiver_at_net: false,
            facing_deep: false,
            pressure,
        }
    }

    /// The node seen from the striker's seat as an observation: the first game of the match at
    /// 0-0, or at deuce for a pressure point; both fatigues at `fatigue`.
    pub fn observation(&self, fatigue: f32) -> Observation {
        let mut o = [0.0; OBSERVATION_SIZE];
        let points = if self.pressure { f32::from(PRESSURE_POINTS) } else { 0.0 };
        o[Feature::AgentPoints.index()] = points;
        o[Feature::OpponentPoints.index()] = points;
        o[Feature::Deuce.index()] = f32::from(u8::from(self.pressure));
        o[Feature::AgentServing.index()] = f32::from(u8::from(self.server == self.striker));
        self.write_point(&mut o, fatigue);
        o
    }

    /// The node at `score` as a match shows it to the striker: the score's features, then the
    /// point's. The score's server and pressure must be the node's (from the agent's seat).
    pub fn observation_at(&self, score: &Score, fatigue: f32) -> Observation {
        debug_assert!(score.server() == self.server && score.is_pressure_point() == self.pressure);
        let mut o = score_view(score);
        self.write_point(&mut o, fatigue);
        o
    }

    /// The point's features: both fatigues, the striker's shots, both positions, the depth.
    fn write_point(&self, o: &mut Observation, fatigue: f32) {
        o[Feature::AgentFatigue.index()] = fatigue;
        o[Feature::OpponentFatigue.index()] = fatigue;
        o[Feature::RallyLength.index()] = f32::from(self.shots);
        let position =
            |at_net: bool| f32::from(if at_net { Position::Net } else { Position::Baseline } as u8);
        o[Feature::AgentPosition.index()] = position(self.striker_at_net);
        o[Feature::OpponentPosition.index()] = position(self.receiver_at_net);
        let depth = if self.facing_deep { BallDepth::Deep } else { BallDepth::Neutral };
        o[Feature::BallDepth.index()] = f32::from(depth as u8);
    }

    fn index(&self) -> usize {
        let mut i = usize::from(self.shots);
        for flag in [
            self.striker == Player::Agent,
            self.server == Player::Agent,
            self.striker_at_net,
            self.receiver_at_net,
            self.facing_deep,
            self.pressure,
        ] {
            i = i * 2 + usize::from(flag);
        }
        i
    }

    /// The nodes where the agent strikes, in a fixed order (what a table of the agent's choices
    /// is written against).
    pub fn agent_nodes() -> Vec<PointNode> {
        PointNode::all().filter(|n| n.striker == Player::Agent).collect()
    }

    /// The nodes where the opponent strikes, in the same order.
    pub fn opponent_nodes() -> Vec<PointNode> {
        PointNode::all().filter(|n| n.striker == Player::Opponent).collect()
    }

    /// Every node, in index order.
    fn all() -> impl Iterator<Item = PointNode> {
        (0..NODES).map(|i| {
            let bit = |k: usize| (i >> k) & 1 == 1;
            let player = |agent: bool| if agent { Player::Agent } else { Player::Opponent };
            PointNode {
                pressure: bit(0),
                facing_deep: bit(1),
                receiver_at_net: bit(2),
                striker_at_net: bit(3),
                server: player(bit(4)),
                striker: player(bit(5)),
                shots: (i >> 6) as u16,
            }
        })
    }
}

const NODES: usize = (STATIONARY_RALLY as usize + 1) << 6;

/// How a side of the point game plays: it optimises, or it plays a fixed stochastic policy (a
/// probability for each action id in a node; only the node's phase's actions may have weight).
#[derive(Clone, Copy)]
pub enum Side<'a> {
    Optimise,
    Fixed(&'a dyn Fn(&PointNode) -> [f64; ACTION_COUNT]),
}

/// A playing style's table as a fixed side of the point game (from either seat).
pub fn style_side(style: Opponent) -> impl Fn(&PointNode) -> [f64; ACTION_COUNT] {
    let table = style.table().expect("a playing style");
    move |node: &PointNode| {
        let mut p = [0.0; ACTION_COUNT];
        let phase = node.phase();
        let row = table.probabilities(phase, node.striker_at_net, node.receiver_at_net);
        for (&action, &w) in phase.actions().iter().zip(row) {
            p[action.id()] = w;
        }
        p
    }
}

/// A deterministic agent policy given as one action per node of `PointNode::agent_nodes()`, as a
/// fixed side; fails if a count or an action does not fit.
pub fn table_side(
    actions: &[Action],
) -> Result<impl Fn(&PointNode) -> [f64; ACTION_COUNT], String> {
    let nodes = PointNode::agent_nodes();
    if actions.len() != nodes.len() {
        return Err(format!("{} actions for {} agent nodes", actions.len(), nodes.len()));
    }
    let mut table = vec![None; NODES];
    for (node, &action) in nodes.iter().zip(actions) {
        if action.phase() != node.phase() {
            return Err(format!("{action} in a {} node", node.phase()));
        }
        table[node.index()] = Some(action);
    }
    Ok(move |node: &PointNode| {
        let mut p = [0.0; ACTION_COUNT];
        p[table[node.index()].expect("an agent node").id()] = 1.0;
        p
    })
}

/// Uniform over the phase's actions (the random policy).
pub fn uniform_side(node: &PointNode) -> [f64; ACTION_COUNT] {
    let mut p = [0.0; ACTION_COUNT];
    let actions = node.phase().actions();
    for action in actions {
        p[action.id()] = 1.0 / actions.len() as f64;
    }
    p
}

/// The solved point game at an opponent skill.
#[derive(Clone, Debug)]
pub struct PointGame {
    skill: f64,
    /// The agent's point-win probability at each node.
    values: Vec<f64>,
    /// Where a side optimised: its best action at each of its nodes.
    best: Vec<Option<Action>>,
}

/// The odds of the striker's `action` at `node`: from the base odds, both skills, both
/// positions, the depth, pressure and the rally.
pub fn shot_odds_at(skill: f64, node: &PointNode, action: Action) -> ShotOdds {
    let agent_strikes = node.striker == Player::Agent;
    let (win, lose) = if agent_strikes {
        striker_factors(AGENT_SKILL, skill)
    } else {
        striker_factors(skill, AGENT_SKILL)
    };
    let context = ShotContext {
        skill,
        fatigue_difference: 0.0,
        pressure: node.pressure,
        rally_length: node.shots,
        agent_at_net: node.striker_at_net,
        opponent_at_net: node.receiver_at_net,
        facing_deep: node.facing_deep,
    };
    shot_odds_with_opponent(action, &context, win, lose)
}

/// The agent's point-win probability when the striker at `node` plays `action` and the point
/// goes on at `values`.
fn action_value(skill: f64, node: &PointNode, action: Action, values: &[f64]) -> f64 {
    let odds = shot_odds_at(skill, node, action);
    let striker_wins = if node.striker == Player::Agent { 1.0 } else { 0.0 };
    odds.win * striker_wins
        + odds.lose * (1.0 - striker_wins)
        + odds.carry_on() * values[next(node, action).index()]
}

/// Value iteration stops when no value moves by more than this.
const TOLERANCE: f64 = 1e-15;
const MAX_SWEEPS: usize = 100_000;

impl PointGame {
    pub fn solve(skill: f64, agent: Side<'_>, opponent: Side<'_>) -> PointGame {
        PointGame::solve_nodes(skill, agent, opponent, PointNode::all())
    }

    /// The agent's point-win probability from the start of one kind of point (its server, on
    /// pressure or not), solving only the nodes such a point reaches.
    pub fn point_win(
        skill: f64,
        agent: Side<'_>,
        opponent: Side<'_>,
        server: Player,
        pressure: bool,
    ) -> f64 {
        let nodes = PointNode::all().filter(|n| n.server == server && n.pressure == pressure);
        let game = PointGame::solve_nodes(skill, agent, opponent, nodes);
        game.value(&PointNode::point_start(server, pressure))
    }

    /// Solves `nodes`, which must hold every node they lead to (the others stay unsolved).
    fn solve_nodes(
        skill: f64,
        agent: Side<'_>,
        opponent: Side<'_>,
        nodes: impl Iterator<Item = PointNode>,
    ) -> PointGame {
        let mut game = PointGame { skill, values: vec![0.5; NODES], best: vec![None; NODES] };
        // The rally's stationary tail leads only to itself: it is solved first, by value
        // iteration over its nodes alone; every other node leads to nodes of more shots, or of
        // as many where the receiver answers the server, so sweeps from the most shots down
        // settle them in a few passes.
        let (tail, rest): (Vec<PointNode>, Vec<PointNode>) =
            nodes.partition(|n| n.shots == STATIONARY_RALLY);
        let rest: Vec<PointNode> = rest.into_iter().rev().collect();
        for nodes in [&tail, &rest] {
            for _ in 0..MAX_SWEEPS {
                let change = nodes
                    .iter()
                    .map(|node| game.update(node, &agent, &opponent))
                    .fold(0.0, f64::max);
                if change < TOLERANCE {
                    break;
                }
            }
        }
        game
    }

    /// One Bellman update of `node`'s value by its striker's side; returns how far it moved.
    fn update(&mut self, node: &PointNode, agent: &Side<'_>, opponent: &Side<'_>) -> f64 {
        let agent_strikes = node.striker == Player::Agent;
        let value_of = |action: Action| action_value(self.skill, node, action, &self.values);
        let side = if agent_strikes { agent } else { opponent };
        let actions = node.phase().actions();
        let (value, action) = match side {
            Side::Fixed(policy) => {
                let p = policy(node);
                (actions.iter().map(|&a| p[a.id()] * value_of(a)).sum(), None)
            }
            Side::Optimise => {
                let scored = actions.iter().map(|&a| (value_of(a), a));
                // The agent maximises its point-win probability, the opponent minimises it; the
                // lowest id among equals.
                let pick = scored
                    .reduce(|b, c| {
                        let better = if agent_strikes { c.0 > b.0 } else { c.0 < b.0 };
                        if better {
                            c
                        } else {
                            b
                        }
                    })
                    .expect("a phase has actions");
                (pick.0, Some(pick.1))
            }
        };
        let i = node.index();
        let change = (value - self.values[i]).abs();
        self.values[i] = value;
        self.best[i] = action;
        change
    }

    /// The agent's point-win probability when the striker at `node` plays `action` and the
    /// point goes on as solved.
    pub fn action_value(&self, node: &PointNode, action: Action) -> f64 {
        action_value(self.skill, node, action, &self.values)
    }

    /// The agent's point-win probability from a node.
    pub fn value(&self, node: &PointNode) -> f64 {
        self.values[node.index()]
    }

    /// The optimising side's action at its node (none where that side plays a fixed policy).
    pub fn best_action(&self, node: &PointNode) -> Option<Action> {
        self.best[node.index()]
    }

    /// The agent's point-win probabilities from the start of a point, serving and returning, on
    /// normal and pressure points.
    pub fn point_win_probabilities(&self) -> PointWinProbabilities {
        let start =
            |server: Player, pressure: bool| self.value(&PointNode::point_start(server, pressure));
        PointWinProbabilities {
            serve: [start(Player::Agent, false), start(Player::Agent, true)],
            ret: [start(Player::Opponent, false), start(Player::Opponent, true)],
        }
    }

    /// The agent's exact match-win probability (fatigue off).
    pub fn match_win(&self, best_of: BestOf) -> f64 {
        ScoringProbabilities::compute(&self.point_win_probabilities(), best_of).match_win
    }
}

/// A stochastic policy of a side: a probability for each action id in a node.
pub type NodePolicy<'a> = &'a dyn Fn(&PointNode) -> [f64; ACTION_COUNT];

/// How often each node is reached in four points, one of each kind (the agent serving and
/// receiving, on normal and on pressure points), both sides playing as given at `skill`: the
/// expected visits of each node (`Visits::at`).
pub struct Visits {
    visits: Vec<f64>,
}

impl Visits {
    pub fn of(skill: f64, agent: NodePolicy<'_>, opponent: NodePolicy<'_>) -> Visits {
        let mut visits = vec![0.0; NODES];
        for server in [Player::Agent, Player::Opponent] {
            for pressure in [false, true] {
                visits[PointNode::point_start(server, pressure).index()] = 1.0;
            }
        }
        let flow = |node: &PointNode, mass: f64, into: &mut Vec<f64>| {
            let policy = if node.striker == Player::Agent { agent } else { opponent };
            let p = policy(node);
            for &action in node.phase().actions() {
                let carried = mass * p[action.id()] * shot_odds_at(skill, node, action).carry_on();
                into[next(node, action).index()] += carried;
            }
        };
        // Before the stationary tail every shot leads on: the server's shot k to the receiver's
        // k, the receiver's to the server's k + 1, so one pass in that order carries every mass.
        let mut order: Vec<PointNode> =
            PointNode::all().filter(|n| n.shots < STATIONARY_RALLY).collect();
        order.sort_by_key(|n| (n.shots, n.striker != n.server));
        for node in &order {
            let mass = visits[node.index()];
            if mass > 0.0 {
                flow(node, mass, &mut visits);
            }
        }
        // The tail leads to itself: its visits are what enters it plus what it carries on, found
        // by iteration (each shot ends the point with probability at least 0.11).
        let tail: Vec<PointNode> =
            PointNode::all().filter(|n| n.shots == STATIONARY_RALLY).collect();
        let entering: Vec<f64> = tail.iter().map(|n| visits[n.index()]).collect();
        for _ in 0..MAX_SWEEPS {
            let mut carried = vec![0.0; NODES];
            for node in &tail {
                flow(node, visits[node.index()], &mut carried);
            }
            let mut change: f64 = 0.0;
            for (node, &enter) in tail.iter().zip(&entering) {
                let value = enter + carried[node.index()];
                change = change.max((value - visits[node.index()]).abs());
                visits[node.index()] = value;
            }
            if change < TOLERANCE {
                break;
            }
        }
        Visits { visits }
    }

    /// The expected visits of `node`.
    pub fn at(&self, node: &PointNode) -> f64 {
        self.visits[node.index()]
    }
}

/// The equilibrium's match-win: both players optimising.
pub fn equilibrium_match_win(skill: f64, best_of: BestOf) -> f64 {
    PointGame::solve(skill, Side::Optimise, Side::Optimise).match_win(best_of)
}

/// A fixed agent policy's exact standing in the playing mode at a skill (fatigue off): its
/// match-win against its own best response and against each style, beside the equilibrium's.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Standing {
    pub skill: f64,
    pub equilibrium: f64,
    pub against_best_response: f64,
    /// What the best response against the policy gains over the equilibrium's value.
    pub exploitability: f64,
    /// Each of `Opponent::STYLES` by name, and the policy's match-win against it.
    pub against_styles: BTreeMap<String, f64>,
}

impl Standing {
    /// A policy's standing from its match-win against any opponent side: its best response
    /// (`Side::Optimise`) and each style's table.
    pub fn from_match_wins(
        skill: f64,
        best_of: BestOf,
        match_win: &dyn Fn(Side<'_>) -> f64,
    ) -> Standing {
        let equilibrium = equilibrium_match_win(skill, best_of);
        let against_best_response = match_win(Side::Optimise);
        let against_styles = Opponent::STYLES
            .iter()
            .map(|&style| (style.name().to_string(), match_win(Side::Fixed(&style_side(style)))))
            .collect();
        Standing {
            skill,
            equilibrium,
            against_best_response,
            exploitability: equilibrium - against_best_response,
            against_styles,
        }
    }

    /// The standing of a policy that plays the same at every score (one table of nodes).
    pub fn of(
        agent: &dyn Fn(&PointNode) -> [f64; ACTION_COUNT],
        skill: f64,
        best_of: BestOf,
    ) -> Standing {
        Standing::from_match_wins(skill, best_of, &|opponent| {
            PointGame::solve(skill, Side::Fixed(agent), opponent).match_win(best_of)
        })
    }
}

/// The node after `node`'s striker plays `action` and the rally goes on.
fn next(node: &PointNode, action: Action) -> PointNode {
    let court = Court {
        agent: if node.striker_at_net { Position::Net } else { Position::Baseline },
        opponent: if node.receiver_at_net { Position::Net } else { Position::Baseline },
        depth: if node.facing_deep { BallDepth::Deep } else { BallDepth::Neutral },
    }
    .after(action);
    // The server's shot k is answered by the receiver's shot k; the receiver's by the server's
    // shot k + 1.
    let shots = if node.striker == node.server { node.shots } else { node.shots + 1 };
    PointNode {
        striker: node.striker.other(),
        server: node.server,
        shots: shots.min(STATIONARY_RALLY),
        striker_at_net: court.opponent == Position::Net,
        receiver_at_net: court.agent == Position::Net,
        facing_deep: court.depth == BallDepth::Deep,
        pressure: node.pressure,
    }
}

/// The agent side of a solved game played in a match: the optimised action at each decision.
impl Policy for PointGame {
    fn select_action(&mut self, state: &Match) -> Action {
        self.best_action(&PointNode::of_match(state)).expect("the agent optimised this game")
    }
}

/// The opponent side of a solved game played in a match (where the opponent optimised).
impl OpponentPolicy for PointGame {
    fn choose(&mut self, state: &Match) -> Action {
        self.best_action(&PointNode::opponent_of_match(state)).expect("the opponent optimised")
    }
}
