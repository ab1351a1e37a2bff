//! A tabular learner beside the network: one cell of action values per point state (the network's
//! point inputs, `tennis_sim::point_phase_state`, with each fatigue in equal bins), learned by
//! double Q-learning from the very batches the network is updated on, so that a run's table shows
//! what its data give a learner that shares nothing between cells (the network shares everything).
//! A cell keeps two halves of estimates; each sample updates one (rows alternate), towards
//! `reward + discount * v`, `v` the other half's value of the next cell's valid action that its own
//! half ranks first (van Hasselt 2010: the tabular form of Double DQN, so that one half's noise
//! does not both pick and value; with one table, the maximum over noisy estimates of the sparse
//! cells deep in a rally biases every shot that prolongs it upwards). Each half's value is the
//! mean of its samples' targets; an action's value is both halves' sample-weighted mean. A cell
//! never visited values every action at 0 and plays the phase's first valid one. A table is
//! saved as MessagePack.

use crate::batch::CpuBatch;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::path::Path;
use tennis_sim::{
    decision_of, greedy_action, point_phase_state, Action, ActionMask, Feature, Observation,
    ACTION_COUNT, OBSERVATION_SIZE,
};
use thiserror::Error;

/// The file a run's table is saved to, in its last checkpoint's directory.
pub const TABULAR_FILE: &str = "tabular.msgpack";

/// The most fatigue bins a table may have.
pub const MAX_FATIGUE_BINS: u16 = 100;

/// The features a cell is keyed by, fatigues binned and the rest as the integers they are.
const KEYED: [Feature; 8] = [
    Feature::AgentServing,
    tennis_sim::POINT_STATE_PRESSURE,
    tennis_sim::POINT_STATE_RALLY,
    Feature::RallyLength,
    Feature::AgentPosition,
    Feature::OpponentPosition,
    Feature::BallDepth,
    Feature::AgentFatigue,
];

/// A cell's key: the keyed features, then the opponent's fatigue bin.
type CellKey = [u16; KEYED.len() + 1];

/// One half of a cell's estimates: each action's mean target and its samples.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
struct Half {
    values: [f64; ACTION_COUNT],
    samples: [u64; ACTION_COUNT],
}

#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
struct Cell {
    halves: [Half; 2],
}

impl Cell {
    /// Each action's value, both halves' sample-weighted mean (0 where neither has a sample).
    fn values(&self) -> [f64; ACTION_COUNT] {
        let [a, b] = &self.halves;
        std::array::from_fn(|i| {
            let n = a.samples[i] + b.samples[i];
            if n == 0 {
                0.0
            } else {
                (a.values[i] * a.samples[i] as f64 + b.values[i] * b.samples[i] as f64) / n as f64
            }
        })
    }

    fn samples(&self) -> [u64; ACTION_COUNT] {
        std::array::from_fn(|i| self.halves[0].samples[i] + self.halves[1].samples[i])
    }

    /// The value half `side`'s target takes from this cell as the next one: the other half's
    /// value of the valid action `side` ranks first (both halves' where the other has no sample).
    fn next_value(&self, side: usize, mask: &ActionMask) -> f64 {
        let picked = greedy_action(&self.halves[side].values.map(|v| v as f32), mask).id();
        let other = &self.halves[1 - side];
        if other.samples[picked] > 0 {
            other.values[picked]
        } else {
            self.values()[picked]
        }
    }
}

#[derive(Debug, Error)]
pub enum TabularError {
    #[error("a tabular learner has 1 to {MAX_FATIGUE_BINS} fatigue bins, not {0}")]
    Bins(u16),
    #[error("{path}: {reason}")]
    File { path: String, reason: String },
}

/// Action values by point state and fatigue bins.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TabularQ {
    fatigue_bins: u16,
    cells: HashMap<CellKey, Cell>,
    /// Rows learned so far: a row's parity is the half it updates.
    rows: u64,
}

impl TabularQ {
    pub fn new(fatigue_bins: u16) -> Result<TabularQ, TabularError> {
        if !(1..=MAX_FATIGUE_BINS).contains(&fatigue_bins) {
            return Err(TabularError::Bins(fatigue_bins));
        }
        Ok(TabularQ { fatigue_bins, cells: HashMap::new(), rows: 0 })
    }

    pub fn fatigue_bins(&self) -> u16 {
        self.fatigue_bins
    }

    /// The cells some sample has reached.
    pub fn cells(&self) -> usize {
        self.cells.len()
    }

    fn key(&self, observation: &[f32]) -> CellKey {
        let mut point: Observation = observation.try_into().expect("observations of 18 floats");
        point_phase_state(&mut point);
        let bin = |fatigue: f32| {
            let bins = f32::from(self.fatigue_bins);
            (fatigue.clamp(0.0, 1.0) * bins).min(bins - 1.0) as u16
        };
        let mut key = [0; KEYED.len() + 1];
        for (k, feature) in key.iter_mut().zip(KEYED) {
            let value = feature.of(&point);
            *k = if feature == Feature::AgentFatigue { bin(value) } else { value as u16 };
        }
        key[KEYED.len()] = bin(Feature::OpponentFatigue.of(&point));
        key
    }

    fn values(&self, observation: &[f32]) -> Option<[f64; ACTION_COUNT]> {
        self.cells.get(&self.key(observation)).map(Cell::values)
    }

    /// The action values of an observation's cell and each one's samples, if some sample
    /// reached it.
    pub fn cell(&self, observation: &[f32]) -> Option<([f64; ACTION_COUNT], [u64; ACTION_COUNT])> {
        self.cells.get(&self.key(observation)).map(|cell| (cell.values(), cell.samples()))
    }

    /// One double Q-learning step on each of the batch's rows, in order.
    pub fn learn(&mut self, batch: &CpuBatch) {
        let rows = batch.observations.chunks_exact(OBSERVATION_SIZE);
        let next_rows = batch.next_observations.chunks_exact(OBSERVATION_SIZE);
        let next_masks = batch.next_masks.chunks_exact(ACTION_COUNT);
        for (i, ((row, next), mask)) in rows.zip(next_rows).zip(next_masks).enumerate() {
            let side = (self.rows % 2) as usize;
            self.rows += 1;
            let discount = f64::from(batch.discounts[i]);
            let next_value = match self.cells.get(&self.key(next)) {
                Some(cell) if discount != 0.0 => {
                    cell.next_value(side, mask.try_into().expect("masks of ten"))
                }
                _ => 0.0,
            };
            let target = f64::from(batch.rewards[i]) + discount * next_value;
            let action = usize::try_from(batch.actions[i]).expect("action ids are 0 to 9");
            let half = &mut self.cells.entry(self.key(row)).or_default().halves[side];
            half.samples[action] += 1;
            let step = 1.0 / half.samples[action] as f64;
            half.values[action] += step * (target - half.values[action]);
        }
    }

    /// The valid action of highest value at each observation; in a cell never visited, the
    /// phase's first valid action.
    pub fn choose(&self, observations: &[Observation]) -> Vec<Action> {
        observations
            .iter()
            .map(|o| {
                let (phase, _) = decision_of(o).expect("observations the rules make");
                let values = self.values(o).unwrap_or_default();
                greedy_action(&values.map(|v| v as f32), &phase.mask())
            })
            .collect()
    }

    /// The share of `observations` whose cell no sample reached.
    pub fn unvisited_share(&self, observations: &[Observation]) -> f64 {
        let unvisited = observations.iter().filter(|o| self.values(&o[..]).is_none()).count();
        unvisited as f64 / observations.len().max(1) as f64
    }

    pub fn save(&self, path: &Path) -> Result<(), TabularError> {
        let error =
            |reason: String| TabularError::File { path: path.display().to_string(), reason };
        let bytes = rmp_serde::to_vec(self).map_err(|e| error(e.to_string()))?;
        std::fs::write(path, bytes).map_err(|e| error(e.to_string()))
    }

    /// A saved table, checked: its bins in range, every value finite, every key a point state's.
    pub fn load(path: &Path) -> Result<TabularQ, TabularError> {
        let error =
            |reason: String| TabularError::File { path: path.display().to_string(), reason };
        let bytes = std::fs::read(path).map_err(|e| error(e.to_string()))?;
        let table: TabularQ = rmp_serde::from_slice(&bytes)
            .map_err(|e| error(format!("not a tabular learner's table ({e})")))?;
        TabularQ::new(table.fatigue_bins).map_err(|e| error(e.to_string()))?;
        let bad = table.cells.iter().find(|(key, cell)| {
            key[KEYED.len()] >= table.fatigue_bins
                || key[KEYED.len() - 1] >= table.fatigue_bins
                || cell.halves.iter().flat_map(|h| h.values).any(|v| !v.is_finite())
        });
        if let Some((key, _)) = bad {
            return Err(error(format!(
                "a cell {key:?} outside {} bins or not finite",
                table.fatigue_bins
            )));
        }
        Ok(table)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use tennis_sim::{Match, MatchConfig};

    /// A batch of one transition from `observation` by `action`, ending the point or going on.
    fn one_row(
        observation: &Observation,
        action: Action,
        reward: f32,
        next: Option<&Match>,
    ) -> CpuBatch {
        let mut batch = CpuBatch::with_capacity(1);
        let (next_observation, mask, discount) = match next {
            Some(m) => (m.observation(), m.action_mask(), 1.0),
            None => (*observation, [true; ACTION_COUNT], 0.0),
        };
        batch.push(observation, action.id(), reward, &next_observation, &mask, discount);
        batch
    }

    #[test]
    fn values_are_the_mean_of_their_targets_and_bootstrap_from_the_next_cell() {
        let serve = Match::new(MatchConfig::evaluation(0.9), 5).unwrap();
        let observation = serve.observation();
        let first = serve.valid_actions()[0];
        let second = serve.valid_actions()[1];
        let mut table = TabularQ::new(10).unwrap();
        assert_eq!(table.choose(&[observation]), vec![first], "unvisited: the first valid action");
        for reward in [1.0, -1.0, 1.0, 1.0] {
            table.learn(&one_row(&observation, second, reward, None));
        }
        assert_eq!(table.values(&observation).unwrap()[second.id()], 0.5);
        assert_eq!(table.choose(&[observation]), vec![second]);
        assert_eq!(table.cells(), 1);
        // The rows alternated halves: the first half's samples of the second action were 1 and 1,
        // the second's -1 and 1. A transition into the served cell, learned by the first half,
        // takes the second half's value (0) of the action the first ranks best (the second, at 1).
        let mut elsewhere = observation;
        elsewhere[Feature::AgentFatigue.index()] = 0.95;
        table.learn(&one_row(&elsewhere, first, 0.25, Some(&serve)));
        assert_eq!(table.values(&elsewhere).unwrap()[first.id()], 0.25);
        // The next row is the second half's, whose best is a tie at 0 (the first valid action,
        // which the first half has no sample of: both halves' mean, 0).
        table.learn(&one_row(&elsewhere, first, 0.25, Some(&serve)));
        assert_eq!(
            table.cell(&elsewhere).unwrap(),
            (
                {
                    let mut values = [0.0; ACTION_COUNT];
                    values[first.id()] = 0.25;
                    values
                },
                {
                    let mut samples = [0; ACTION_COUNT];
                    samples[first.id()] = 2;
                    samples
                }
            )
        );
        assert_eq!(table.cells(), 2, "fatigue 0.95 is another bin than the serve's 0");
        assert_eq!(table.unvisited_share(&[observation, elsewhere]), 0.0);
    }

    #[test]
    fn the_score_is_not_a_cell_but_each_fatigue_bin_is() {
        let table = TabularQ::new(4).unwrap();
        let m = Match::new(MatchConfig::evaluation(0.9), 9).unwrap();
        let mut observation = m.observation();
        let key = table.key(&observation);
        observation[Feature::AgentGames.index()] = 3.0;
        assert_eq!(table.key(&observation), key, "the games are cleared");
        observation[Feature::OpponentFatigue.index()] = 0.26;
        assert_ne!(table.key(&observation), key);
        observation[Feature::OpponentFatigue.index()] = 1.0;
        assert_eq!(table.key(&observation)[KEYED.len()], 3, "fatigue 1 is in the last bin");
    }

    #[test]
    fn a_table_round_trips_and_bad_files_are_refused() {
        let dir = std::env::temp_dir().join(format!("tabular-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let m = Match::new(MatchConfig::evaluation(0.9), 3).unwrap();
        let mut table = TabularQ::new(20).unwrap();
        table.learn(&one_row(&m.observation(), m.valid_actions()[0], 1.0, None));
        let path = dir.join("tabular.msgpack");
        table.save(&path).unwrap();
        assert_eq!(TabularQ::load(&path).unwrap(), table);
        std::fs::write(&path, b"not a table").unwrap();
        assert!(TabularQ::load(&path).unwrap_err().to_string().contains("not a tabular learner's"));
        assert!(TabularQ::new(0).is_err() && TabularQ::new(MAX_FATIGUE_BINS + 1).is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
