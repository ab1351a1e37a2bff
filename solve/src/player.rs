//! The game's optimum as a player: the best shot at every state of the game as played, read from
//! a solved game (`solve` with every table kept) and held compactly, so that the simulator plays
//! it at the speed of a table lookup.
//!
//! A point's decisions depend on the score, the opponent's fatigue at the point's start (on the
//! solve's grid: the nearest grid point is played) and, inside the point, the rally length, the
//! agent's position and its fatigue (exact, on its lattice). For each score and grid point the
//! actions along the agent's fatigue are kept as runs (the action changes at a few fatigues
//! only). The opponent's fatigue at the point's start is read back from its fatigue now and the
//! rally length (its effort per shot is known), so that the player needs no memory of the point.

use crate::game::{decisions, Agent, PointDecisions, Solution};
use crate::lattice::{FatigueRules, OpponentGrid};
use rayon::prelude::*;
use tennis_sim::score_chain::ScoreChain;
use tennis_sim::tennis_match::{Match, Position};
use tennis_sim::{Action, BestOf, Policy, Score};

/// One point's decisions as runs along the agent's fatigue.
struct PointRuns {
    /// Where each (rally length, position)'s runs start in `runs`, and the end.
    offsets: Vec<u32>,
    /// (the first agent fatigue of the run in units, the action's id).
    runs: Vec<(u16, u8)>,
    /// The action from the stationary tail's length on, by position.
    tail: [u8; 2],
}

impl PointRuns {
    fn new(map: &PointDecisions) -> PointRuns {
        let mut offsets = Vec::with_capacity(usize::from(map.tail()) * 2 + 1);
        let mut runs: Vec<(u16, u8)> = Vec::new();
        for rally in 0..map.tail() {
            for at_net in [false, true] {
                offsets.push(runs.len() as u32);
                let first = runs.len();
                for i in 0..map.width() {
                    // A state no point reaches takes its neighbour's action.
                    let Some(action) = map.action(rally, at_net, i) else { continue };
                    let id = action.id() as u8;
                    if runs.len() == first || runs.last().map(|r| r.1) != Some(id) {
                        runs.push((if runs.len() == first { 0 } else { i as u16 }, id));
                    }
                }
            }
        }
        offsets.push(runs.len() as u32);
        let tail = [false, true]
            .map(|net| map.action(map.tail(), net, 0).map_or(u8::MAX, |a| a.id() as u8));
        PointRuns { offsets, runs, tail }
    }

    fn action(&self, rally: u16, at_net: bool, agent: usize) -> Option<Action> {
        let k = usize::from(rally) * 2 + usize::from(at_net);
        if k + 1 >= self.offsets.len() {
            return Action::from_id(usize::from(self.tail[usize::from(at_net)]));
        }
        let runs = &self.runs[self.offsets[k] as usize..self.offsets[k + 1] as usize];
        let after = runs.partition_point(|&(start, _)| usize::from(start) <= agent);
        runs.get(after.checked_sub(1)?).and_then(|&(_, id)| Action::from_id(usize::from(id)))
    }
}

/// The game's optimum at one skill and match length, as a player.
pub struct OptimumPolicy {
    skill: f64,
    chain: ScoreChain,
    rules: FatigueRules,
    grid: OpponentGrid,
    /// By score, then the opponent's grid point; empty where the match is over.
    points: Vec<Vec<PointRuns>>,
}

impl OptimumPolicy {
    /// The player of `solution`'s best play; `solution` must have kept every score's table.
    pub fn new(solution: &Solution) -> OptimumPolicy {
        let spec = &solution.spec;
        let chain = &solution.chain;
        let points = (0..chain.len())
            .into_par_iter()
            .map(|s| match chain.successors(s) {
                None => Vec::new(),
                Some(_) => (0..spec.grid.count)
                    .map(|j| PointRuns::new(&decisions(solution, Agent::Optimum, s, j)))
                    .collect(),
            })
            .collect();
        OptimumPolicy {
            skill: spec.skill,
            chain: ScoreChain::new(spec.best_of),
            rules: spec.rules.clone(),
            grid: spec.grid,
            points,
        }
    }

    pub fn skill(&self) -> f64 {
        self.skill
    }

    pub fn best_of(&self) -> BestOf {
        self.chain.best_of()
    }

    /// How many runs it holds (its size: three bytes each, about).
    pub fn runs(&self) -> usize {
        self.points.iter().flatten().map(|p| p.runs.len()).sum()
    }

    /// The opponent's fatigue at the point's start, given it now, `rally` shots of the agent's
    /// into the point (each added the opponent's effort at the rally length after it).
    fn opponent_at_start(&self, now: f64, rally: u16) -> f64 {
        let rules = &self.rules;
        (1..=rally).rev().fold(now, |o, r| {
            let effort =
                rules.opponent_intensity * (1.0 + rules.opponent_rally_coefficient * f64::from(r));
            (o - effort).max(0.0)
        })
    }

    /// The optimum's shot at `score`, `rally` shots into the point, at the net or not, at both
    /// players' fatigues now; `None` for a score of another match length, one that is over, or a
    /// state no point reaches.
    pub fn action_at(
        &self,
        score: &Score,
        rally: u16,
        at_net: bool,
        fatigue: (f64, f64),
    ) -> Option<Action> {
        let s = self.chain.index_of(score)?;
        let start = self.opponent_at_start(fatigue.1, rally);
        let j = ((start / self.grid.spacing).round() as usize).min(self.grid.count - 1);
        let agent = (fatigue.0 / self.rules.agent_unit).round() as usize;
        self.points.get(s)?.get(j)?.action(rally, at_net, agent.min(self.rules.agent_cap))
    }

    /// The optimum's shot in a match of its own game (skill, length, fatigue on).
    pub fn choose(&self, state: &Match) -> Action {
        let at_net = state.agent_position() == Position::Net;
        self.action_at(state.score(), state.rally_length(), at_net, state.fatigue())
            .filter(|a| state.valid_actions().contains(a))
            .unwrap_or_else(|| {
                panic!("the optimum has no shot for a state of its own game: {state:?}")
            })
    }
}

impl Policy for &OptimumPolicy {
    fn select_action(&mut self, state: &Match) -> Action {
        self.choose(state)
    }
}
