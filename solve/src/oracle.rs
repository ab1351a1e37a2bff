//! The exact win-maximising oracle. A point is a small Markov decision process over (rally length,
//! agent at the net, pressure), with the fatigue difference taken as 0; dynamic programming gives
//! the action that maximises the probability of winning the point and that probability on serve
//! and on return. A Markov chain over the scoring turns point probabilities into the analytic
//! probability of winning a game, a tiebreak, a set and the match. Since an action affects the
//! match only through the point's outcome, point-by-point maximisation maximises the match win.

use crate::policy_value::ObservationPolicy;
use serde::{Deserialize, Serialize};
use tennis_sim::action::{Action, Phase};
use tennis_sim::court::Court;
use tennis_sim::decisions::{self, DecisionState};
use tennis_sim::observation::{decision_of, Observation};
use tennis_sim::policy::Policy;
use tennis_sim::rules::{PRESSURE_POINTS, SET_GAMES, TIEBREAK_POINTS, WIN_MARGIN};
use tennis_sim::score::BestOf;
use tennis_sim::shot::{shot_odds, ShotContext, ShotOdds};
use tennis_sim::tennis_match::{Match, Position};

const STATIONARY_RALLY: usize = decisions::STATIONARY_RALLY as usize;
const RALLY_STATES: usize = STATIONARY_RALLY + 1;

/// How the point's dynamic programme combines the valid actions of a state.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PointObjective {
    /// The best action (the oracle).
    WinMaximising,
    /// The mean over the valid actions (the uniformly random baseline, evaluated exactly).
    UniformRandom,
}

/// The agent's probability of winning a point, on serve and on return, on normal points
/// (index 0) and on pressure points (index 1).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PointWinProbabilities {
    pub serve: [f64; 2],
    pub ret: [f64; 2],
}

#[derive(Clone, Copy, Debug, PartialEq)]
struct Choice {
    value: f64,
    action: Action,
}

/// The solved point for one opponent skill.
#[derive(Clone, Debug)]
pub struct PointModel {
    skill: f64,
    objective: PointObjective,
    /// Indexed by pressure.
    serve: [Choice; 2],
    ret: [Choice; 2],
    /// Indexed by pressure, then rally length (capped at `STATIONARY_RALLY`), then agent at net.
    rally: [[[Choice; 2]; RALLY_STATES]; 2],
}

impl PointModel {
    pub fn solve(skill: f64, objective: PointObjective) -> PointModel {
        let unset = Choice { value: f64::NAN, action: Action::RallyNeutral };
        let mut model = PointModel {
            skill,
            objective,
            serve: [unset; 2],
            ret: [unset; 2],
            rally: [[[unset; 2]; RALLY_STATES]; 2],
        };
        for pressure in [false, true] {
            model.solve_pressure(pressure);
        }
        model
    }

    fn context(&self, pressure: bool, rally_length: usize, agent_at_net: bool) -> ShotContext {
        ShotContext {
            skill: self.skill,
            fatigue_difference: 0.0,
            pressure,
            rally_length: rally_length as u16,
            agent_at_net,
            opponent_at_net: false,
            facing_deep: false,
        }
    }

    /// Combines the valid actions of a state; `continuation(action)` is the value of the state
    /// the rally continues in.
    fn choose(
        &self,
        phase: Phase,
        context: &ShotContext,
        continuation: impl Fn(Action) -> f64,
    ) -> Choice {
        let values = phase.actions().iter().map(|&action| {
            let odds = shot_odds(action, context);
            (action, odds.win + odds.carry_on() * continuation(action))
        });
        match self.objective {
            PointObjective::WinMaximising => {
                let mut best = Choice { value: f64::NEG_INFINITY, action: phase.actions()[0] };
                for (action, value) in values {
                    if value > best.value {
                        best = Choice { value, action };
                    }
                }
                best
            }
            PointObjective::UniformRandom => {
                let n = phase.actions().len() as f64;
                let value = values.map(|(_, v)| v).sum::<f64>() / n;
                Choice { value, action: phase.actions()[0] }
            }
        }
    }

    fn solve_pressure(&mut self, pressure: bool) {
        let p = usize::from(pressure);
        // The stationary tail (rally length 16 and beyond) by value iteration; it contracts since
        // every shot ends the point with probability at least 0.11.
        let mut tail = [0.0f64; 2];
        for _ in 0..10_000 {
            let mut next = [Choice { value: 0.0, action: Action::RallyNeutral }; 2];
            for (net, slot) in next.iter_mut().enumerate() {
                let context = self.context(pressure, STATIONARY_RALLY, net == 1);
                *slot = self.choose(Phase::Rally, &context, |a| {
                    tail[usize::from(Court::agent_at_net_after(a, net == 1))]
                });
            }
            let change = (next[0].value - tail[0]).abs().max((next[1].value - tail[1]).abs());
            tail = [next[0].value, next[1].value];
            self.rally[p][STATIONARY_RALLY] = next;
            if change < 1e-15 {
                break;
            }
        }
        for rally_length in (1..STATIONARY_RALLY).rev() {
            for net in 0..2 {
                let context = self.context(pressure, rally_length, net == 1);
                let following = &self.rally[p][rally_length + 1];
                let choice = self.choose(Phase::Rally, &context, |a| {
                    following[usize::from(Court::agent_at_net_after(a, net == 1))].value
                });
                self.rally[p][rally_length][net] = choice;
            }
        }
        // Serves and returns leave the agent at the baseline.
        let first_rally_shot = self.rally[p][1][0].value;
        let context = self.context(pressure, 0, false);
        self.serve[p] = self.choose(Phase::Serve, &context, |_| first_rally_shot);
        self.ret[p] = self.choose(Phase::Return, &context, |_| first_rally_shot);
    }

    pub fn skill(&self) -> f64 {
        self.skill
    }

    /// The value of a decision state in `phase`: the probability of winning the point from it
    /// (under the model's objective).
    pub fn state_value(&self, phase: Phase, state: DecisionState) -> f64 {
        let p = usize::from(state.pressure);
        match phase {
            Phase::Serve => self.serve[p].value,
            Phase::Return => self.ret[p].value,
            Phase::Rally => {
                let r = usize::from(state.rally_length).min(STATIONARY_RALLY);
                self.rally[p][r][usize::from(state.agent_at_net)].value
            }
        }
    }

    /// The probability of winning the point from `state` by playing `action` now and following
    /// the model's policy afterwards.
    pub fn action_value(&self, state: DecisionState, action: Action) -> f64 {
        let (odds, continuation) = self.action_outcomes(state, action);
        odds.win + odds.carry_on() * continuation
    }

    /// What `action` in `state` leads to: its odds of winning and losing the point now, and the
    /// value of the state the rally goes on in (under the model's policy afterwards).
    pub fn action_outcomes(&self, state: DecisionState, action: Action) -> (ShotOdds, f64) {
        let p = usize::from(state.pressure);
        let r = usize::from(state.rally_length).min(STATIONARY_RALLY);
        let continuation = match action.phase() {
            Phase::Serve | Phase::Return => self.rally[p][1][0].value,
            Phase::Rally => {
                let next = (r + 1).min(STATIONARY_RALLY);
                self.rally[p][next]
                    [usize::from(Court::agent_at_net_after(action, state.agent_at_net))]
                .value
            }
        };
        let context = self.context(state.pressure, r, state.agent_at_net);
        (shot_odds(action, &context), continuation)
    }

    /// The point-win probability `action` gives up in `state` against the best action (the
    /// exact regret of the decision, for the win-maximising model).
    pub fn regret(&self, state: DecisionState, action: Action) -> f64 {
        (self.state_value(action.phase(), state) - self.action_value(state, action)).max(0.0)
    }

    pub fn point_win_probabilities(&self) -> PointWinProbabilities {
        PointWinProbabilities {
            serve: [self.serve[0].value, self.serve[1].value],
            ret: [self.ret[0].value, self.ret[1].value],
        }
    }

    /// The oracle's action in a state (meaningful for `WinMaximising`).
    pub fn best_action(
        &self,
        phase: Phase,
        pressure: bool,
        rally_length: u16,
        agent_at_net: bool,
    ) -> Action {
        let p = usize::from(pressure);
        match phase {
            Phase::Serve => self.serve[p].action,
            Phase::Return => self.ret[p].action,
            Phase::Rally => {
                let r = usize::from(rally_length).min(STATIONARY_RALLY);
                self.rally[p][r][usize::from(agent_at_net)].action
            }
        }
    }
}

/// The win-maximising policy for a fixed opponent skill.
#[derive(Clone, Debug)]
pub struct OraclePolicy {
    model: PointModel,
}

impl OraclePolicy {
    pub fn new(skill: f64) -> OraclePolicy {
        OraclePolicy { model: PointModel::solve(skill, PointObjective::WinMaximising) }
    }

    pub fn model(&self) -> &PointModel {
        &self.model
    }
}

impl ObservationPolicy for OraclePolicy {
    fn choose(&mut self, observations: &[Observation]) -> Vec<Action> {
        observations
            .iter()
            .map(|o| {
                let (phase, s) = decision_of(o).expect("observations the rules make");
                self.model.best_action(phase, s.pressure, s.rally_length, s.agent_at_net)
            })
            .collect()
    }
}

impl Policy for OraclePolicy {
    #[inline]
    fn select_action(&mut self, state: &Match) -> Action {
        self.model.best_action(
            state.phase(),
            state.is_pressure_point(),
            state.rally_length(),
            state.agent_position() == Position::Net,
        )
    }
}

/// The analytic probabilities of winning each unit of the score.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ScoringProbabilities {
    pub game_on_serve: f64,
    pub game_on_return: f64,
    /// A tiebreak whose first point the agent serves.
    pub tiebreak_serving_first: f64,
    /// A set whose first game the agent serves.
    pub set_serving_first: f64,
    /// The match (the agent serves its first game).
    pub match_win: f64,
}

impl ScoringProbabilities {
    pub fn compute(points: &PointWinProbabilities, best_of: BestOf) -> ScoringProbabilities {
        let chain = ScoringChain::new(*points);
        ScoringProbabilities {
            game_on_serve: chain.game[1],
            game_on_return: chain.game[0],
            tiebreak_serving_first: chain.tiebreak[1],
            set_serving_first: chain.set(true, 0, 0)[1].iter().sum(),
            match_win: chain.match_from(best_of.sets_to_win(), true, 0, 0),
        }
    }
}

/// Win probability of a level contest decided by a two-point lead, when the agent wins each
/// two-point block outright with probability `win_both` and loses it with `lose_both`.
fn level_race(win_both: f64, lose_both: f64) -> f64 {
    win_both / (win_both + lose_both)
}

struct ScoringChain {
    points: PointWinProbabilities,
    /// A game won, by whether the agent serves it.
    game: [f64; 2],
    /// A tiebreak won, by whether the agent serves its first point.
    tiebreak: [f64; 2],
}

impl ScoringChain {
    fn new(points: PointWinProbabilities) -> ScoringChain {
        let mut chain = ScoringChain { points, game: [0.0; 2], tiebreak: [0.0; 2] };
        for agent_serving in [false, true] {
            chain.game[usize::from(agent_serving)] = chain.game_from_love(agent_serving);
            chain.tiebreak[usize::from(agent_serving)] = chain.tiebreak_from(agent_serving, 0, 0);
        }
        chain
    }

    fn point(&self, agent_serving: bool, pressure: bool) -> f64 {
        let p = usize::from(pressure);
        if agent_serving {
            self.points.serve[p]
        } else {
            self.points.ret[p]
        }
    }

    /// A normal game with a fixed server.
    fn game_from_love(&self, agent_serving: bool) -> f64 {
        let deuce = {
            let p = self.point(agent_serving, true);
            level_race(p * p, (1.0 - p) * (1.0 - p))
        };
        // g[a][b]: the agent wins from a-b, for a, b in 0..=3 (3-3 is deuce).
        let mut g = [[0.0f64; 5]; 5];
        for a in (0..=4usize).rev() {
            for b in (0..=4usize).rev() {
                g[a][b] = match (a, b) {
                    (4, _) => 1.0,
                    (_, 4) => 0.0,
                    (3, 3) => deuce,
                    _ => {
                        let p = self.point(agent_serving, false);
                        p * g[a + 1][b] + (1.0 - p) * g[a][b + 1]
                    }
                };
            }
        }
        g[0][0]
    }

    /// A tiebreak from `a`-`b`; the first point's server serves again every four points.
    fn tiebreak_from(&self, agent_served_first: bool, a: u16, b: u16) -> f64 {
        if a >= TIEBREAK_POINTS && a >= b + WIN_MARGIN {
            return 1.0;
        }
        if b >= TIEBREAK_POINTS && b >= a + WIN_MARGIN {
            return 0.0;
        }
        let pressure = a >= PRESSURE_POINTS && b >= PRESSURE_POINTS;
        if a == b && a >= TIEBREAK_POINTS - 1 {
            // The next two points are served one by each player.
            let (s, r) = (self.point(true, pressure), self.point(false, pressure));
            return level_race(s * r, (1.0 - s) * (1.0 - r));
        }
        let first_server_serves = (a + b).div_ceil(2).is_multiple_of(2);
        let p = self.point(first_server_serves == agent_served_first, pressure);
        p * self.tiebreak_from(agent_served_first, a + 1, b)
            + (1.0 - p) * self.tiebreak_from(agent_served_first, a, b + 1)
    }

    /// A set from `a`-`b` games: `[lost, won][next set's first server is the agent]`.
    fn set(&self, agent_served_first: bool, a: u8, b: u8) -> [[f64; 2]; 2] {
        let agent_serves = agent_served_first == (a + b).is_multiple_of(2);
        // The next set's first game goes to whoever receives this game (or the tiebreak's first
        // point).
        let next_agent = usize::from(!agent_serves);
        let mut outcome = [[0.0; 2]; 2];
        if a == SET_GAMES && b == SET_GAMES {
            let p = self.tiebreak[usize::from(agent_serves)];
            outcome[1][next_agent] = p;
            outcome[0][next_agent] = 1.0 - p;
            return outcome;
        }
        let p = self.game[usize::from(agent_serves)];
        for (probability, (a, b)) in [(p, (a + 1, b)), (1.0 - p, (a, b + 1))] {
            let margin = u16::from(a.abs_diff(b));
            if a.max(b) >= SET_GAMES && margin >= WIN_MARGIN {
                outcome[usize::from(a > b)][next_agent] += probability;
            } else {
                let rest = self.set(agent_served_first, a, b);
                for won in 0..2 {
                    for next in 0..2 {
                        outcome[won][next] += probability * rest[won][next];
                    }
                }
            }
        }
        outcome
    }

    /// The match from `a`-`b` sets with the given first server of the current set.
    fn match_from(&self, sets_to_win: u8, agent_serves_first: bool, a: u8, b: u8) -> f64 {
        if a == sets_to_win {
            return 1.0;
        }
        if b == sets_to_win {
            return 0.0;
        }
        let outcome = self.set(agent_serves_first, 0, 0);
        let mut total = 0.0;
        for (won, by_next) in outcome.iter().enumerate() {
            for (next_agent, probability) in by_next.iter().enumerate() {
                let (a, b) = if won == 1 { (a + 1, b) } else { (a, b + 1) };
                total += probability * self.match_from(sets_to_win, next_agent == 1, a, b);
            }
        }
        total
    }
}
