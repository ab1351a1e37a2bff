//! The game's values at every point's start, kept from a solve (`GameValues`): the match-win
//! probability of the game's optimum by score, the agent's fatigue on its lattice and the
//! opponent's, interpolated between the grid's points (the estimate's rounding). Read at any
//! match's point start, exact or not, they are the control variate of `game_value`, which needs
//! only that they be one fixed function of the state: a coarse grid costs variance, not bias.
//!
//! Stored as f32 (MessagePack, the tables as little-endian bytes) in the per-user cache beside
//! the players: `tennis-solve values` solves them once per skill and match length.

use crate::cache::{self, cache_root};
use crate::game::{action_values, solve, GameSpec, Probe, Solution, Table};
use crate::lattice::{FatigueRules, OpponentGrid, Rounding};
use crate::score_chain::ScoreChain;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use tennis_sim::tennis_match::Position;
use tennis_sim::{Action, BestOf, Match, Player};

/// The opponent grid's spacing of the values the cache holds: coarse, since the values only
/// steer the variance (`docs/results/game-optimum.md` measures what a finer one buys).
pub const VALUES_SPACING: f64 = 0.1;

/// The version of the values' file; a file of another is solved again.
const FORMAT: u32 = 1;

#[derive(Serialize, Deserialize)]
struct Stored {
    format: u32,
    skill: f64,
    best_of: BestOf,
    rules: FatigueRules,
    grid: OpponentGrid,
    /// The start's value (0-0, both fresh, the agent serving).
    start: f64,
    /// By score: opponent-major f32 tables (little-endian), empty where the match is over.
    #[serde(with = "serde_bytes")]
    tables: Vec<u8>,
    /// Where each score's table starts in `tables`, in f32s; one past the last at the end.
    offsets: Vec<u64>,
}

/// Each action of a state's phase with its value at one grid row of the opponent's fatigue.
type RowValues = Vec<(Action, f64)>;

/// The game's optimum's values at every point's start of one skill and match length.
pub struct GameValues {
    chain: ScoreChain,
    stored: Stored,
}

impl GameValues {
    /// The values of `solution`, which must have kept every score's table.
    pub fn new(solution: &Solution) -> GameValues {
        let spec = &solution.spec;
        let width = spec.rules.agent_cap + 1;
        let mut tables = Vec::new();
        let mut offsets = vec![0u64];
        for s in 0..solution.chain.len() {
            if solution.chain.successors(s).is_some() {
                for j in 0..spec.grid.count {
                    for i in 0..width {
                        let v = solution.value(s, j, i).expect("every table kept");
                        tables.extend((v as f32).to_le_bytes());
                    }
                }
            }
            offsets.push(tables.len() as u64 / 4);
        }
        let stored = Stored {
            format: FORMAT,
            skill: spec.skill,
            best_of: spec.best_of,
            rules: spec.rules.clone(),
            grid: spec.grid,
            start: solution.match_win(),
            tables,
            offsets,
        };
        GameValues { chain: ScoreChain::new(spec.best_of), stored }
    }

    /// Solves the paper's game at `skill` and `best_of` on a grid of `spacing` and keeps its values.
    pub fn solved(skill: f64, best_of: BestOf, spacing: f64) -> GameValues {
        let spec = GameSpec::paper(skill, best_of, spacing);
        GameValues::new(&solve(&spec, Rounding::Interpolate, |_| true))
    }

    pub fn skill(&self) -> f64 {
        self.stored.skill
    }

    pub fn best_of(&self) -> BestOf {
        self.stored.best_of
    }

    /// The solve's match-win from the start.
    pub fn start(&self) -> f64 {
        self.stored.start
    }

    /// The value at a point's start of `state` (a match of this length; 1 or 0 once it is over):
    /// the score's table at the agent's fatigue (the nearest lattice point, clamped to the cap)
    /// and the opponent's, interpolated between its grid points.
    pub fn at(&self, state: &Match) -> f64 {
        if let Some(winner) = state.score().winner() {
            return f64::from(u8::from(winner == Player::Agent));
        }
        let s = self.chain.index_of(state.score()).expect("a score of the values' match length");
        let Stored { rules, grid, offsets, tables, .. } = &self.stored;
        let first = offsets[s] as usize;
        let read = |k: usize| {
            let b = &tables[4 * (first + k)..4 * (first + k) + 4];
            f64::from(f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
        };
        let width = rules.agent_cap + 1;
        let (agent, opponent) = state.fatigue();
        let i = ((agent / rules.agent_unit).round() as usize).min(rules.agent_cap);
        let (a, b, t) = grid.place(opponent, Rounding::Interpolate);
        let low = read(a * width + i);
        if t == 0.0 {
            low
        } else {
            low + t * (read(b * width + i) - low)
        }
    }

    /// The table of score `s` as the solver reads it (1 or 0 where the match is over).
    fn table(&self, s: usize) -> Table {
        if let Some(winner) = self.chain.score(s).winner() {
            return Table::Constant(f64::from(u8::from(winner == Player::Agent)));
        }
        let Stored { offsets, tables, .. } = &self.stored;
        let bytes = &tables[4 * offsets[s] as usize..4 * offsets[s + 1] as usize];
        Table::Values(
            bytes
                .chunks_exact(4)
                .map(|b| f64::from(f32::from_le_bytes([b[0], b[1], b[2], b[3]])))
                .collect(),
        )
    }

    /// The game's value of every action of `state`'s phase (a match of this length, against the
    /// paper's opponent, fatigue on): its match-win with the best play after the shot, the point
    /// solved from the two successors' values, interpolated between the grid's rows as `at` is.
    /// `None` where the match is over or no point reaches the state.
    pub fn action_values(&self, state: &Match) -> Option<Vec<(Action, f64)>> {
        let (low, high) = self.row_action_values(state)?;
        let Some((high, t)) = high else { return Some(low) };
        Some(
            low.iter()
                .zip(&high)
                .map(|(&(action, x), &(_, y))| (action, x + t * (y - x)))
                .collect(),
        )
    }

    /// What playing `action` in `state` gives up against the best action, in match-win: each of
    /// the two grid rows' regret (its best action's value less `action`'s, the point solved with
    /// the opponent's fatigue at that row all through it), interpolated between them as `at` is.
    /// Each row is one consistent solve of the point, so summed over a match the regrets keep
    /// the shortfall from the game's optimum (the regret of the interpolated values would lose
    /// the gap between the best of an interpolation and the interpolation of the bests). `None`
    /// where the match is over, no point reaches the state or `action` is not of its phase.
    pub fn regret(&self, state: &Match, action: Action) -> Option<f64> {
        let row_regret = |q: &[(Action, f64)]| {
            let best = q.iter().map(|&(_, v)| v).fold(f64::NEG_INFINITY, f64::max);
            q.iter().find(|&&(a, _)| a == action).map(|&(_, v)| (best - v).max(0.0))
        };
        let (low, high) = self.row_action_values(state)?;
        let low = row_regret(&low)?;
        match high {
            None => Some(low),
            Some((high, t)) => Some(low + t * (row_regret(&high)? - low)),
        }
    }

    /// Every action's value of `state` at the grid row below the opponent's fatigue at the
    /// point's start and, where it lies between two rows, at the row above with its weight.
    fn row_action_values(&self, state: &Match) -> Option<(RowValues, Option<(RowValues, f64)>)> {
        let s = self.chain.index_of(state.score())?;
        let [won, lost] = self.chain.successors(s)?;
        let Stored { skill, best_of, rules, grid, .. } = &self.stored;
        let spec = GameSpec {
            skill: *skill,
            best_of: *best_of,
            rules: rules.clone(),
            grid: *grid,
            tolerance: 0.0,
        };
        let (agent, opponent) = state.fatigue();
        let start = rules.opponent_at_start(opponent, state.rally_length());
        let (a, b, t) = grid.place(start, Rounding::Interpolate);
        let tables = [self.table(won), self.table(lost)];
        let row = |j: usize| {
            let mut probe = Probe {
                rally: state.rally_length(),
                net: state.agent_position() == Position::Net,
                agent: (agent / rules.agent_unit).round() as usize,
                values: Vec::new(),
            };
            action_values(
                &spec,
                Rounding::Interpolate,
                &self.chain,
                s,
                [&tables[0], &tables[1]],
                j,
                &mut probe,
            );
            probe.values
        };
        let low = row(a);
        if low.is_empty() {
            return None;
        }
        Some((low, (t != 0.0).then(|| (row(b), t))))
    }

    /// Writes the values to `path` (MessagePack).
    pub fn save(&self, path: &Path) -> Result<(), String> {
        cache::save(path, &self.stored, "the values")
    }

    /// Reads values that `save` wrote.
    pub fn load(path: &Path) -> Result<GameValues, String> {
        let stored: Stored = cache::load(path, "the game's values")?;
        if stored.format != FORMAT {
            return Err(format!(
                "{}: values of format {}, not {FORMAT}",
                path.display(),
                stored.format
            ));
        }
        let chain = ScoreChain::new(stored.best_of);
        let whole = stored.offsets.len() == chain.len() + 1
            && stored.offsets.last().copied() == Some(stored.tables.len() as u64 / 4);
        if !whole {
            return Err(format!(
                "{}: the values' tables do not fit the score chain",
                path.display()
            ));
        }
        Ok(GameValues { chain, stored })
    }

    /// The values at `skill` and `best_of` from the per-user cache, or a one-line error that says
    /// how to solve them.
    pub fn cached(skill: f64, best_of: BestOf) -> Result<GameValues, String> {
        let path = values_path(skill, best_of, VALUES_SPACING);
        if !path.exists() {
            let sets = best_of.sets_to_win() * 2 - 1;
            return Err(format!(
                "no game values at skill {skill} best of {sets} ({} is missing): solve them once with \
                 `tennis-solve values --skills {skill} --best-of {sets}` (about {} minutes on two cores)",
                path.display(),
                if best_of == BestOf::One { 1 } else { 4 }
            ));
        }
        GameValues::load(&path)
    }
}

/// Where the cache keeps the values at `skill`, `best_of` and the grid's `spacing`.
pub fn values_path(skill: f64, best_of: BestOf, spacing: f64) -> PathBuf {
    let sets = best_of.sets_to_win() * 2 - 1;
    cache_root()
        .join("values")
        .join(format!("best-of-{sets}-skill-{skill:.4}-spacing-{spacing}.msgpack"))
}
