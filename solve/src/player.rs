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

use crate::cache::{self, cache_root};
use crate::game::{decisions, Agent, PointDecisions, Solution};
use crate::lattice::{FatigueRules, OpponentGrid};
use crate::score_chain::ScoreChain;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use tennis_sim::tennis_match::{Match, Position};
use tennis_sim::{Action, BestOf, Policy, Score};

/// One point's decisions as runs along the agent's fatigue.
#[derive(Serialize, Deserialize)]
struct PointRuns {
    /// How many runs each (rally length, position) has, in that order.
    #[serde(with = "serde_bytes")]
    counts: Vec<u8>,
    /// The runs, three bytes each: the run's first agent fatigue in units (little-endian) and the
    /// action's id.
    #[serde(with = "serde_bytes")]
    runs: Vec<u8>,
    /// The action from the stationary tail's length on, by position.
    tail: [u8; 2],
}

impl PointRuns {
    fn new(map: &PointDecisions) -> PointRuns {
        let mut counts = Vec::with_capacity(usize::from(map.tail()) * 2);
        let mut runs: Vec<u8> = Vec::new();
        for rally in 0..map.tail() {
            for at_net in [false, true] {
                let mut count = 0u8;
                let mut last = None;
                for i in 0..map.width() {
                    // A state no point reaches takes its neighbour's action.
                    let Some(action) = map.action(rally, at_net, i) else { continue };
                    if last != Some(action) {
                        let start = if count == 0 { 0 } else { i as u16 };
                        runs.extend(start.to_le_bytes());
                        runs.push(action.id() as u8);
                        count =
                            count.checked_add(1).expect("fewer than 256 runs along the fatigue");
                        last = Some(action);
                    }
                }
                counts.push(count);
            }
        }
        let tail = [false, true]
            .map(|net| map.action(map.tail(), net, 0).map_or(u8::MAX, |a| a.id() as u8));
        PointRuns { counts, runs, tail }
    }

    fn action(&self, rally: u16, at_net: bool, agent: usize) -> Option<Action> {
        let k = usize::from(rally) * 2 + usize::from(at_net);
        if k >= self.counts.len() {
            return Action::from_id(usize::from(self.tail[usize::from(at_net)]));
        }
        let first: usize = self.counts[..k].iter().map(|&c| usize::from(c)).sum();
        let runs = &self.runs[3 * first..3 * (first + usize::from(self.counts[k]))];
        let start = |run: &[u8]| usize::from(u16::from_le_bytes([run[0], run[1]]));
        let run = runs.chunks_exact(3).take_while(|run| start(run) <= agent).last()?;
        Action::from_id(usize::from(run[2]))
    }
}

/// What a player's file holds (`OptimumPolicy::save`).
#[derive(Serialize, Deserialize)]
struct Stored {
    format: u32,
    skill: f64,
    best_of: BestOf,
    rules: FatigueRules,
    grid: OpponentGrid,
    /// The solve's match-win from the start (the estimate's grid, interpolated).
    estimate: f64,
    /// By score, then the opponent's grid point; empty where the match is over.
    points: Vec<Vec<PointRuns>>,
}

/// The version of the player's file; a file of another is solved again.
const FORMAT: u32 = 1;

/// The game's optimum at one skill and match length, as a player.
pub struct OptimumPolicy {
    chain: ScoreChain,
    stored: Stored,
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
        let stored = Stored {
            format: FORMAT,
            skill: spec.skill,
            best_of: spec.best_of,
            rules: spec.rules.clone(),
            grid: spec.grid,
            estimate: solution.match_win(),
            points,
        };
        OptimumPolicy { chain: ScoreChain::new(spec.best_of), stored }
    }

    /// Writes the player to `path` (MessagePack).
    pub fn save(&self, path: &Path) -> Result<(), String> {
        cache::save(path, &self.stored, "the player")
    }

    /// Reads a player that `save` wrote.
    pub fn load(path: &Path) -> Result<OptimumPolicy, String> {
        let stored: Stored = cache::load(path, "a solved optimum")?;
        if stored.format != FORMAT {
            return Err(format!(
                "{}: a player of format {}, not {FORMAT}",
                path.display(),
                stored.format
            ));
        }
        Ok(OptimumPolicy { chain: ScoreChain::new(stored.best_of), stored })
    }

    /// The solved optimum at `skill` and `best_of` from the per-user cache (`cache_path`), or a
    /// one-line error that says how to solve it.
    pub fn cached(skill: f64, best_of: BestOf) -> Result<OptimumPolicy, String> {
        let path = cache_path(skill, best_of, PLAYER_SPACING);
        if !path.exists() {
            let sets = best_of.sets_to_win() * 2 - 1;
            return Err(format!(
                "no solved optimum at skill {skill} best of {sets} ({} is missing): solve it once with \
                 `tennis-solve player --skills {skill} --best-of {sets}` (about {} minutes on two cores)",
                path.display(),
                if best_of == BestOf::One { 3 } else { 15 }
            ));
        }
        OptimumPolicy::load(&path)
    }

    pub fn skill(&self) -> f64 {
        self.stored.skill
    }

    /// The solve's match-win of its best play from the start.
    pub fn estimate(&self) -> f64 {
        self.stored.estimate
    }

    pub fn best_of(&self) -> BestOf {
        self.stored.best_of
    }

    /// How many runs it holds (three bytes each).
    pub fn runs(&self) -> usize {
        self.stored.points.iter().flatten().map(|p| p.runs.len() / 3).sum()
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
        let start = self.stored.rules.opponent_at_start(fatigue.1, rally);
        self.action_at_start(score, rally, at_net, fatigue.0, start)
    }

    /// `action_at` with the opponent's fatigue at the point's start (the solve's own key).
    pub fn action_at_start(
        &self,
        score: &Score,
        rally: u16,
        at_net: bool,
        agent_fatigue: f64,
        opponent_at_start: f64,
    ) -> Option<Action> {
        let s = self.chain.index_of(score)?;
        let Stored { grid, rules, points, .. } = &self.stored;
        let j = ((opponent_at_start / grid.spacing).round() as usize).min(grid.count - 1);
        let agent = (agent_fatigue / rules.agent_unit).round() as usize;
        points.get(s)?.get(j)?.action(rally, at_net, agent.min(rules.agent_cap))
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

/// The opponent grid's spacing of the players the cache holds (`docs/results/game-optimum.md`
/// compares their play with a finer grid's).
pub const PLAYER_SPACING: f64 = 0.025;

/// Where the per-user cache keeps the player at `skill`, `best_of` and grid `spacing`: under
/// `optimum/`.
pub fn cache_path(skill: f64, best_of: BestOf, spacing: f64) -> PathBuf {
    let sets = best_of.sets_to_win() * 2 - 1;
    cache_root()
        .join("optimum")
        .join(format!("best-of-{sets}-skill-{skill:.4}-spacing-{spacing}-v{FORMAT}.msgpack"))
}
