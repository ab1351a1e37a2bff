//! The optimum of the game as played: the best policy against the paper's opponent with fatigue
//! on, over the score, both fatigues and the point's state, and its match-win probability.
//!
//! The state at a point's start is (score, agent fatigue, opponent fatigue); a table per score
//! holds the value at every agent fatigue of its lattice and every opponent fatigue of the grid.
//! Inside a point the opponent's fatigue follows from its value at the point's start and the
//! rally length alone, exactly; the agent's follows its shots on its lattice, exactly. Only at a
//! point's end is the opponent's fatigue put back on the grid: rounded down (the lower bound),
//! up (the upper bound) or interpolated (the estimate). The bounds hold where the value does not
//! fall as the opponent tires (checked on every table: `Solution::monotone_breach`; it falls a
//! little in a few states, `docs/results/game-optimum.md`). Scores are
//! solved successors first (strongly connected components: deuces and long tiebreaks are
//! iterated to a fixed point, from 0 for the lower bound and 1 for the upper, so that every
//! iterate stays a bound).

use crate::lattice::{FatigueRules, OpponentGrid, Rounding};
use crate::score_chain::ScoreChain;
use crate::{PointModel, PointObjective};
use petgraph::algo::tarjan_scc;
use petgraph::graph::DiGraph;
use rayon::prelude::*;
use tennis_sim::court::Court;
use tennis_sim::decisions::STATIONARY_RALLY;
use tennis_sim::rules::RESCALED_OUTCOME_TOTAL;
use tennis_sim::rules::{FATIGUE_LOSE_SLOPE, FATIGUE_WIN_SLOPE, MAX_OUTCOME_PROBABILITY};
use tennis_sim::{shot_odds, Action, BestOf, Phase, Player, ShotContext, ShotOdds};

/// What to solve: the opponent's skill, the match's length, the fatigue rules and the grid.
#[derive(Clone, Debug)]
pub struct GameSpec {
    pub skill: f64,
    pub best_of: BestOf,
    pub rules: FatigueRules,
    pub grid: OpponentGrid,
    /// A cyclic component (a deuce, a long tiebreak) is iterated until no value moves by more.
    pub tolerance: f64,
}

impl GameSpec {
    /// The paper's game at `skill`, the opponent's fatigue on a grid of `spacing`.
    pub fn paper(skill: f64, best_of: BestOf, spacing: f64) -> GameSpec {
        let rules = FatigueRules::paper();
        let grid = OpponentGrid::new(spacing, rules.opponent_cap);
        GameSpec { skill, best_of, rules, grid, tolerance: 1e-8 }
    }

    /// The same game without fatigue (the point model's).
    pub fn fatigue_free(skill: f64, best_of: BestOf) -> GameSpec {
        let rules = FatigueRules::off();
        let grid = OpponentGrid::new(1.0, rules.opponent_cap);
        GameSpec { skill, best_of, rules, grid, tolerance: 1e-13 }
    }
}

/// A value at every (opponent grid point, agent lattice point), opponent-major.
#[derive(Clone, Debug)]
pub enum Table {
    Constant(f64),
    Values(Vec<f64>),
}

impl Table {
    #[inline]
    fn at(&self, width: usize, j: usize, i: usize) -> f64 {
        match self {
            Table::Constant(v) => *v,
            Table::Values(v) => v[j * width + i],
        }
    }
}

/// A solved game under one rounding: the value table of every score still kept.
pub struct Solution {
    pub spec: GameSpec,
    pub rounding: Rounding,
    pub chain: ScoreChain,
    /// Indexed by the chain's score; `None` where the table was let go.
    pub tables: Vec<Option<Table>>,
    /// How many point solves it took (a cyclic component's scores once per sweep).
    pub point_solves: usize,
    /// The largest breaches of monotonicity over every table solved (`monotone_breach`): the
    /// bounds hold where the opponent's is 0.
    pub monotone_breach: Breach,
}

impl Solution {
    fn width(&self) -> usize {
        self.spec.rules.agent_cap + 1
    }

    /// The match-win probability from the start: both players fresh, 0-0, the agent serving.
    pub fn match_win(&self) -> f64 {
        self.tables[0].as_ref().expect("the start is kept").at(self.width(), 0, 0)
    }

    /// The value at score `s` at the grid's opponent fatigue `j` and agent lattice fatigue `i`.
    pub fn value(&self, s: usize, j: usize, i: usize) -> Option<f64> {
        self.tables[s].as_ref().map(|t| t.at(self.width(), j, i))
    }
}

/// How far a table is from monotone: the most a value falls as the opponent's fatigue rises (the
/// bounds' premise: they round only the opponent's fatigue), and the most it rises as the
/// agent's does (not needed by the bounds, the agent's fatigue being exact; shown for the record).
fn monotone_breach(values: &[f64], width: usize) -> Breach {
    let mut breach = Breach::default();
    for (row, above) in values.chunks(width).zip(values.chunks(width).skip(1)) {
        for (here, there) in row.iter().zip(above) {
            breach.opponent = breach.opponent.max(here - there);
        }
    }
    for row in values.chunks(width) {
        for pair in row.windows(2) {
            breach.agent = breach.agent.max(pair[1] - pair[0]);
        }
    }
    breach
}

/// Breaches of monotonicity (`monotone_breach`), 0 where none.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct Breach {
    pub opponent: f64,
    pub agent: f64,
}

impl Breach {
    fn max(self, other: Breach) -> Breach {
        Breach { opponent: self.opponent.max(other.opponent), agent: self.agent.max(other.agent) }
    }
}

/// A shot's odds as a function of the fatigue difference: the fatigue-free odds of the action in
/// its state, the fatigue factors, the clamp and the rescale (`shot_odds`' order; the factors
/// commute).
#[derive(Clone, Copy, Debug)]
struct ShotLine {
    win: f64,
    lose: f64,
}

impl ShotLine {
    fn new(action: Action, skill: f64, pressure: bool, rally_length: u16, at_net: bool) -> Self {
        let context = ShotContext {
            skill,
            fatigue_difference: 0.0,
            pressure,
            rally_length,
            agent_at_net: at_net,
            opponent_at_net: false,
            facing_deep: false,
        };
        let ShotOdds { win, lose } = shot_odds(action, &context);
        assert!(win + lose < 1.0 && win.max(lose) < MAX_OUTCOME_PROBABILITY, "no clamp at d = 0");
        ShotLine { win, lose }
    }

    #[inline]
    fn at(self, d: f64) -> (f64, f64) {
        let w = (self.win * (1.0 - FATIGUE_WIN_SLOPE * d)).clamp(0.0, MAX_OUTCOME_PROBABILITY);
        let l = (self.lose * (1.0 + FATIGUE_LOSE_SLOPE * d)).clamp(0.0, MAX_OUTCOME_PROBABILITY);
        let total = w + l;
        let scale = if total > 1.0 { RESCALED_OUTCOME_TOTAL / total } else { 1.0 };
        (w * scale, l * scale)
    }
}

/// Who plays the agent's shots.
#[derive(Clone, Copy)]
pub enum Agent<'a> {
    /// The best action in every state: the game's optimum.
    Optimum,
    /// A policy of the point's state alone (phase, pressure, rally length, at the net), whatever
    /// the score and both fatigues: its value in the game as played (the point optimum's:
    /// `point_optimum`).
    PointPolicy(&'a (dyn Fn(Phase, bool, u16, bool) -> Action + Sync)),
    /// A policy of the point's state and both fatigues, whatever the score but for who serves and
    /// whether the point is a pressure point: its value in the game as played (a priced point
    /// optimum's: `crate::priced`).
    Decided(&'a FatiguePolicy),
}

/// A point's decisions at every state of the point and both fatigues, by whether the point is a
/// pressure point and whether the agent serves it, and by the opponent's grid point at its start
/// (a solve's grid).
pub struct FatiguePolicy {
    /// `[pressure][serving][j]`.
    pub decisions: [[Vec<PointDecisions>; 2]; 2],
}

impl FatiguePolicy {
    /// The same policy with `to` played wherever `from` was.
    pub fn replaced(&self, from: Action, to: Action) -> FatiguePolicy {
        let decisions = self.decisions.each_ref().map(|by_serving| {
            by_serving.each_ref().map(|rows| rows.iter().map(|d| d.replaced(from, to)).collect())
        });
        FatiguePolicy { decisions }
    }

    fn at(&self, pressure: bool, serving: bool, j: usize) -> &PointDecisions {
        &self.decisions[usize::from(pressure)][usize::from(serving)][j]
    }
}

impl Agent<'_> {
    /// The actions weighed in a state: all of its phase's, or the policy's one.
    fn choices(self, phase: Phase, pressure: bool, rally: u16, at_net: bool) -> &'static [Action] {
        match self {
            Agent::Optimum => phase.actions(),
            Agent::PointPolicy(policy) => {
                let action = policy(phase, pressure, rally, at_net);
                std::slice::from_ref(&Action::ALL[action.id()])
            }
            // Its actions vary with the agent's fatigue: every action of the phase is weighed,
            // each only where it is the one decided (`PointProblem::solve_row`).
            Agent::Decided(_) => phase.actions(),
        }
    }
}

/// The point optimum (`crate::OraclePolicy`, the best policy of the fatigue-free point
/// model) at `skill`, as a point policy.
pub fn point_optimum(skill: f64) -> impl Fn(Phase, bool, u16, bool) -> Action + Sync {
    let model = PointModel::solve(skill, PointObjective::WinMaximising);
    move |phase, pressure, rally, at_net| model.best_action(phase, pressure, rally, at_net)
}

/// A shot's value: won, lost or going on, with the odds (w, l).
#[inline(always)]
fn shot_value((w, l): (f64, f64), won: f64, lost: f64, on: f64) -> f64 {
    w * won + l * lost + (1.0 - w - l) * on
}

/// The best action at every state of one point: by rally length, position (baseline, net) and the
/// agent's fatigue on its lattice, for one opponent fatigue at the point's start (`decisions`).
pub struct PointDecisions {
    width: usize,
    tail: u16,
    /// `[r][net][i]`: the action's id, `u8::MAX` where the state cannot occur.
    actions: Vec<u8>,
    /// The action from the stationary tail's length on, by position (baseline, net).
    tail_actions: [u8; 2],
}

impl PointDecisions {
    fn new(width: usize, tail: u16) -> PointDecisions {
        let actions = vec![u8::MAX; usize::from(tail) * 2 * width];
        PointDecisions { width, tail, actions, tail_actions: [u8::MAX; 2] }
    }

    /// The same decisions with `to` played wherever `from` was.
    pub fn replaced(&self, from: Action, to: Action) -> PointDecisions {
        let swap = |id: u8| if id == from.id() as u8 { to.id() as u8 } else { id };
        PointDecisions {
            width: self.width,
            tail: self.tail,
            actions: self.actions.iter().map(|&id| swap(id)).collect(),
            tail_actions: self.tail_actions.map(swap),
        }
    }

    /// The rally length from which the state stops changing (the stationary tail's).
    pub fn tail(&self) -> u16 {
        self.tail
    }

    /// The agent's lattice points: its cap in units, plus one.
    pub fn width(&self) -> usize {
        self.width
    }

    fn slot(&self, rally: u16, at_net: bool, agent: usize) -> usize {
        (usize::from(rally) * 2 + usize::from(at_net)) * self.width + agent
    }

    /// The action at rally length `rally`, at the net or not, the agent's fatigue `agent` lattice
    /// units; `None` where no point gets there. From the stationary tail's length on the state
    /// stops changing (both players capped), and so does the action.
    pub fn action(&self, rally: u16, at_net: bool, agent: usize) -> Option<Action> {
        if agent >= self.width {
            return None;
        }
        let id = if rally >= self.tail {
            self.tail_actions[usize::from(at_net)]
        } else {
            self.actions[self.slot(rally, at_net, agent)]
        };
        Action::from_id(usize::from(id))
    }
}

/// Everything one point's solve reads: the score's facts and its two successors' tables.
struct PointProblem<'a> {
    spec: &'a GameSpec,
    rounding: Rounding,
    agent: Agent<'a>,
    pressure: bool,
    serving: bool,
    won: &'a Table,
    lost: &'a Table,
    /// Rally lengths past which the state no longer changes (both players capped, the long-rally
    /// factors all applied).
    tail: u16,
}

/// The lowest agent fatigue (in units) reachable after `shots` shots of a point from 0.
fn lowest_agent(rules: &FatigueRules, shots: u16) -> usize {
    let first = [Phase::Serve, Phase::Return]
        .iter()
        .flat_map(|p| p.actions())
        .map(|a| rules.agent_steps[a.id()])
        .min()
        .unwrap_or(0);
    let rally = Phase::Rally.actions().iter().map(|a| rules.agent_steps[a.id()]).min().unwrap_or(0);
    if shots == 0 {
        0
    } else {
        (first + rally * usize::from(shots - 1)).min(rules.agent_cap)
    }
}

/// The first rally length at which every point has reached its stationary state.
fn tail_length(rules: &FatigueRules) -> u16 {
    let mut o = 0.0;
    let mut r: u16 = 0;
    loop {
        let next = rules.opponent_after(o, r + 1);
        if r >= STATIONARY_RALLY && lowest_agent(rules, r) == rules.agent_cap && next == o {
            return r;
        }
        o = next;
        r += 1;
    }
}

impl PointProblem<'_> {
    /// A successor's value at the point's end, the opponent's fatigue `o_end` placed on the grid;
    /// as a padded column over the agent's fatigue after the shot (before its recovery).
    fn end_column(&self, table: &Table, o_end: f64, pad: usize, out: &mut [f64]) {
        let rules = &self.spec.rules;
        let width = rules.agent_cap + 1;
        let (a, b, t) = self.spec.grid.place(o_end, self.rounding);
        for (x, slot) in out.iter_mut().enumerate().take(width + pad) {
            let (_, i) = rules.agent_after(x.min(rules.agent_cap), 0);
            let low = table.at(width, a, i);
            *slot = if t == 0.0 { low } else { low + t * (table.at(width, b, i) - low) };
        }
    }

    /// The values at the point's start for opponent grid point `j`, over the agent's lattice;
    /// the best actions kept in `decisions` and every action's value at one state in `probe`,
    /// where given.
    fn solve_row(
        &self,
        j: usize,
        row: &mut [f64],
        mut decisions: Option<&mut PointDecisions>,
        mut probe: Option<&mut Probe>,
    ) {
        let spec = self.spec;
        let rules = &spec.rules;
        let cap = rules.agent_cap;
        let width = cap + 1;
        let unit = rules.agent_unit;
        let pad = *rules.agent_steps.iter().max().expect("actions") + 1;
        // The opponent's fatigue before the agent's shot at each rally length.
        let mut opponent = Vec::with_capacity(usize::from(self.tail) + 1);
        opponent.push(spec.grid.value(j));
        for r in 1..=self.tail {
            opponent.push(rules.opponent_after(opponent[usize::from(r - 1)], r));
        }
        let mut won_end = vec![0.0; width + pad];
        let mut lost_end = vec![0.0; width + pad];
        // next[net][x]: the value at the next rally length with the agent at fatigue min(x, cap).
        let mut next = [vec![0.0; width + pad], vec![0.0; width + pad]];
        let mut here = [vec![0.0; width], vec![0.0; width]];

        // The stationary tail: both capped, d = cap * unit - opponent.
        let o_tail = opponent[usize::from(self.tail)];
        self.end_column(self.won, rules.opponent_point_end(o_tail), pad, &mut won_end);
        self.end_column(self.lost, rules.opponent_point_end(o_tail), pad, &mut lost_end);
        let d_tail = cap as f64 * unit - o_tail;
        let (w_end, l_end) = (won_end[cap], lost_end[cap]);
        let decided = match self.agent {
            Agent::Decided(policy) => Some(policy.at(self.pressure, self.serving, j)),
            _ => None,
        };
        let shots: [Vec<(Action, (f64, f64))>; 2] = std::array::from_fn(|net| {
            let at_net = net == 1;
            let choices = self.agent.choices(Phase::Rally, self.pressure, self.tail, at_net);
            let line = |a| ShotLine::new(a, spec.skill, self.pressure, self.tail, at_net);
            (choices.iter())
                .filter(|&&a| {
                    decided.is_none_or(|map| map.action(self.tail, at_net, cap) == Some(a))
                })
                .map(|&a| (a, line(a).at(d_tail)))
                .collect()
        });
        let mut tail = [0.0f64; 2];
        for _ in 0..100_000 {
            let mut change: f64 = 0.0;
            for net in 0..2 {
                let mut best = f64::NEG_INFINITY;
                for &(action, (w, l)) in &shots[net] {
                    let cont = tail[usize::from(Court::agent_at_net_after(action, net == 1))];
                    best = best.max(shot_value((w, l), w_end, l_end, cont));
                }
                change = change.max((best - tail[net]).abs());
                tail[net] = best;
            }
            if change < 1e-15 {
                break;
            }
        }
        for net in 0..2 {
            next[net].fill(tail[net]);
        }
        if let Some(probe) = probe.as_deref_mut().filter(|p| p.rally >= self.tail) {
            for &(action, (w, l)) in &shots[usize::from(probe.net)] {
                let cont = tail[usize::from(Court::agent_at_net_after(action, probe.net))];
                probe.values.push((action, shot_value((w, l), w_end, l_end, cont)));
            }
        }
        if let Some(map) = decisions.as_deref_mut() {
            for net in 0..2 {
                // The best action at the fixed point, the first of equals.
                let mut best = (f64::NEG_INFINITY, u8::MAX);
                for &(action, (w, l)) in &shots[net] {
                    let cont = tail[usize::from(Court::agent_at_net_after(action, net == 1))];
                    let q = shot_value((w, l), w_end, l_end, cont);
                    if q > best.0 {
                        best = (q, action.id() as u8);
                    }
                }
                map.tail_actions[net] = best.1;
            }
        }

        let mut d = vec![0.0; width];
        for r in (0..self.tail).rev() {
            let o = opponent[usize::from(r)];
            let o_end = rules.opponent_point_end(o);
            self.end_column(self.won, o_end, pad, &mut won_end);
            self.end_column(self.lost, o_end, pad, &mut lost_end);
            let low = lowest_agent(rules, r);
            for (i, slot) in d.iter_mut().enumerate().skip(low) {
                *slot = i as f64 * unit - o;
            }
            let phase = match (r, self.serving) {
                (0, true) => Phase::Serve,
                (0, false) => Phase::Return,
                _ => Phase::Rally,
            };
            // After the serve or the return the agent stands at the baseline; the net is
            // reachable from the second rally shot on.
            let nets: &[bool] = if r <= 1 { &[false] } else { &[false, true] };
            for &net in nets {
                let out = &mut here[usize::from(net)];
                out[low..].fill(f64::NEG_INFINITY);
                for &action in self.agent.choices(phase, self.pressure, r, net) {
                    let line = ShotLine::new(action, spec.skill, self.pressure, r, net);
                    let step = rules.agent_steps[action.id()];
                    let cont = &next[usize::from(Court::agent_at_net_after(action, net))];
                    for i in low..width {
                        if decided.is_some_and(|map| map.action(r, net, i) != Some(action)) {
                            continue;
                        }
                        let x = i + step;
                        let q = shot_value(line.at(d[i]), won_end[x], lost_end[x], cont[x]);
                        if q > out[i] {
                            out[i] = q;
                        }
                    }
                }
                if let Some(probe) = probe
                    .as_deref_mut()
                    .filter(|p| p.rally == r && p.net == net && p.agent >= low && p.agent < width)
                {
                    let i = probe.agent;
                    for &action in self.agent.choices(phase, self.pressure, r, net) {
                        let line = ShotLine::new(action, spec.skill, self.pressure, r, net);
                        let x = i + rules.agent_steps[action.id()];
                        let cont = next[usize::from(Court::agent_at_net_after(action, net))][x];
                        let q = shot_value(line.at(d[i]), won_end[x], lost_end[x], cont);
                        probe.values.push((action, q));
                    }
                }
                if let Some(map) = decisions.as_deref_mut() {
                    // The first action that reaches the best value, in each state.
                    for &action in self.agent.choices(phase, self.pressure, r, net).iter().rev() {
                        let line = ShotLine::new(action, spec.skill, self.pressure, r, net);
                        let step = rules.agent_steps[action.id()];
                        let cont = &next[usize::from(Court::agent_at_net_after(action, net))];
                        for i in low..width {
                            let x = i + step;
                            let q = shot_value(line.at(d[i]), won_end[x], lost_end[x], cont[x]);
                            if q == out[i] {
                                let slot = map.slot(r, net, i);
                                map.actions[slot] = action.id() as u8;
                            }
                        }
                    }
                }
            }
            for &net in nets {
                let n = usize::from(net);
                next[n][..width].copy_from_slice(&here[n]);
                let capped = here[n][cap];
                next[n][width..].fill(capped);
            }
        }
        row.copy_from_slice(&next[0][..width]);
    }
}

/// `agent`'s decisions in every state of a point at score `s` from the opponent's grid fatigue `j`
/// at its start, read from `solution`, which must have kept both successors' tables.
pub fn decisions(solution: &Solution, agent: Agent<'_>, s: usize, j: usize) -> PointDecisions {
    let chain = &solution.chain;
    let [won, lost] = chain.successors(s).expect("a score being played");
    let score = chain.score(s);
    let kept = |t: usize| solution.tables[t].as_ref().expect("the successors' tables are kept");
    let spec = &solution.spec;
    let problem = PointProblem {
        spec,
        rounding: solution.rounding,
        agent,
        pressure: score.is_pressure_point(),
        serving: score.server() == Player::Agent,
        won: kept(won),
        lost: kept(lost),
        tail: tail_length(&spec.rules),
    };
    let width = spec.rules.agent_cap + 1;
    let mut map = PointDecisions::new(width, problem.tail);
    problem.solve_row(j, &mut vec![0.0; width], Some(&mut map), None);
    map
}

/// The best decisions of a point played for the terminal values `won` and `lost` (tables over the
/// opponent's grid and the agent's lattice at the next point's start, in any units), from the
/// opponent's grid point `j` at its start; every action's value at `probe`'s state where given.
pub(crate) fn decisions_for(
    spec: &GameSpec,
    [pressure, serving]: [bool; 2],
    [won, lost]: [&Table; 2],
    j: usize,
    probe: Option<&mut Probe>,
) -> PointDecisions {
    let problem = PointProblem {
        spec,
        rounding: Rounding::Interpolate,
        agent: Agent::Optimum,
        pressure,
        serving,
        won,
        lost,
        tail: tail_length(&spec.rules),
    };
    let width = spec.rules.agent_cap + 1;
    let mut map = PointDecisions::new(width, problem.tail);
    problem.solve_row(j, &mut vec![0.0; width], Some(&mut map), probe);
    map
}

/// One state of a point whose every action is valued (`action_values`): the rally length, the
/// agent at the net or not, its fatigue in lattice units.
#[derive(Clone, Debug, Default)]
pub struct Probe {
    pub rally: u16,
    pub net: bool,
    pub agent: usize,
    /// Each action of the state's phase with its value (match-win), once solved; empty where no
    /// point reaches the state.
    pub values: Vec<(Action, f64)>,
}

/// Every action's value at `probe`'s state of a point played from score `s` (its successors'
/// tables `won` and `lost`) with the opponent at grid point `j` at the point's start: the game's
/// action values, the best play after the shot.
pub fn action_values(
    spec: &GameSpec,
    rounding: Rounding,
    chain: &ScoreChain,
    s: usize,
    [won, lost]: [&Table; 2],
    j: usize,
    probe: &mut Probe,
) {
    let score = chain.score(s);
    let problem = PointProblem {
        spec,
        rounding,
        agent: Agent::Optimum,
        pressure: score.is_pressure_point(),
        serving: score.server() == Player::Agent,
        won,
        lost,
        tail: tail_length(&spec.rules),
    };
    let width = spec.rules.agent_cap + 1;
    problem.solve_row(j, &mut vec![0.0; width], None, Some(probe));
}

/// Solves the game of `spec` under `rounding` for the agent's best play. `keep` says which
/// scores' tables outlive the solve (the start's always does); the others are let go as soon as
/// nothing reads them.
pub fn solve(spec: &GameSpec, rounding: Rounding, keep: impl Fn(usize) -> bool) -> Solution {
    evaluate(spec, rounding, Agent::Optimum, keep)
}

/// The value of `agent`'s play in the game of `spec` under `rounding` (its best play: `solve`).
pub fn evaluate(
    spec: &GameSpec,
    rounding: Rounding,
    agent: Agent<'_>,
    keep: impl Fn(usize) -> bool,
) -> Solution {
    let chain = ScoreChain::new(spec.best_of);
    let n = chain.len();
    let mut graph = DiGraph::<(), ()>::with_capacity(n, 2 * n);
    let nodes: Vec<_> = (0..n).map(|_| graph.add_node(())).collect();
    for s in 0..n {
        if let Some(next) = chain.successors(s) {
            for t in next {
                graph.add_edge(nodes[s], nodes[t], ());
            }
        }
    }
    // Successors first.
    let components = tarjan_scc(&graph);
    let component_of = {
        let mut of = vec![0; n];
        for (c, members) in components.iter().enumerate() {
            for node in members {
                of[node.index()] = c;
            }
        }
        of
    };
    // The last component that reads each score's table.
    let mut last_reader = vec![0; n];
    for (s, &component) in component_of.iter().enumerate() {
        for t in chain.successors(s).into_iter().flatten() {
            last_reader[t] = last_reader[t].max(component);
        }
    }
    let width = spec.rules.agent_cap + 1;
    let rows = spec.grid.count;
    let tail = tail_length(&spec.rules);
    let start = match rounding {
        Rounding::Down => 0.0,
        Rounding::Up => 1.0,
        Rounding::Interpolate => 0.5,
    };
    let mut point_solves = 0;
    let mut breach = Breach::default();
    let mut tables: Vec<Option<Table>> = (0..n)
        .map(|s| {
            chain
                .score(s)
                .winner()
                .map(|w| Table::Constant(f64::from(u8::from(w == Player::Agent))))
        })
        .collect();
    for (c, members) in components.iter().enumerate() {
        let members: Vec<usize> = members.iter().map(|m| m.index()).collect();
        if chain.score(members[0]).is_over() {
            continue;
        }
        let cyclic = members.len() > 1;
        if cyclic {
            for &s in &members {
                tables[s] = Some(Table::Values(vec![start; width * rows]));
            }
        }
        loop {
            let mut change: f64 = 0.0;
            for &s in &members {
                point_solves += 1;
                let [won, lost] = chain.successors(s).expect("a score being played");
                let score = chain.score(s);
                let problem = PointProblem {
                    spec,
                    rounding,
                    agent,
                    pressure: score.is_pressure_point(),
                    serving: score.server() == Player::Agent,
                    won: tables[won].as_ref().expect("successors are solved first"),
                    lost: tables[lost].as_ref().expect("successors are solved first"),
                    tail,
                };
                let mut values = vec![0.0; width * rows];
                values
                    .par_chunks_mut(width)
                    .enumerate()
                    .for_each(|(j, row)| problem.solve_row(j, row, None, None));
                if let Some(Table::Values(old)) = &tables[s] {
                    for (a, b) in old.iter().zip(&values) {
                        change = change.max((a - b).abs());
                    }
                }
                tables[s] = Some(Table::Values(values));
            }
            if !cyclic || change < spec.tolerance {
                break;
            }
        }
        for &s in &members {
            if let Some(Table::Values(values)) = &tables[s] {
                breach = breach.max(monotone_breach(values, width));
            }
        }
        for t in 0..n {
            if last_reader[t] == c && t != 0 && !keep(t) && !chain.score(t).is_over() {
                tables[t] = None;
            }
        }
    }
    Solution { spec: spec.clone(), rounding, chain, tables, point_solves, monotone_breach: breach }
}
