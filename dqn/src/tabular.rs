//! A tabular learner beside the network: one cell of action values per point state (the network's
//! point inputs, `tennis_sim::point_phase_state`, with each fatigue in equal bins), learned by
//! double Q-learning from the very batches the network is updated on, so that a run's table shows
//! what its data give a learner that shares nothing between cells (the network shares everything).
//! A cell keeps two halves of estimates; each transition belongs to one (by a hash of where it
//! starts and leads, not of its outcome, so that the halves learn from disjoint data however often
//! a transition is drawn) and moves its action's
//! value towards `reward + discount * v`, `v` the other half's value of the next cell's valid
//! action that its own half ranks first (van Hasselt 2010, the tabular form of Double DQN), by a
//! step of `n^-0.7` at its n-th sample (a polynomial step: with `1/n`, Q-learning forgets its
//! first, immature targets exponentially slowly, Even-Dar and Mansour 2003). An action's value is
//! both halves' sample-weighted mean. Only sampled actions are ranked; a row is not learned from
//! (yet) where the next cell's half has no sampled valid action or the other half no sample of
//! the one it ranks first (no value is invented: an unsampled action valued 0 is optimistic
//! wherever the point is more likely lost than won, and the bias climbs the rally), and a cell
//! without a sampled valid action plays the phase's first one. Measured against the point model's
//! exact values in the fatigue-free game (the example `tabular_check`), from random play: about
//! 0.02-0.04 below them at the serve and the first rally shot (one table with `1/n` steps: 0.10-0.30
//! above). A table is saved as MessagePack.

use crate::batch::CpuBatch;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::hash::{Hash, Hasher};
use std::path::Path;
use tennis_sim::{
    decision_of, greedy_action, point_phase_state, Action, ActionMask, Feature, Observation,
    ACTION_COUNT, OBSERVATION_SIZE,
};
use thiserror::Error;

/// The file a run's table is saved to, in its last checkpoint's directory.
pub const TABULAR_FILE: &str = "tabular.msgpack";

/// A value's step at its n-th sample is n^-STEP_EXPONENT (1/n at 1).
const STEP_EXPONENT: f64 = 0.7;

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

impl Half {
    /// One sample of `action`'s target.
    fn learn(&mut self, action: usize, target: f64) {
        self.samples[action] += 1;
        let step = (self.samples[action] as f64).powf(-STEP_EXPONENT);
        self.values[action] += step * (target - self.values[action]);
    }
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
    /// value of the sampled valid action `side` ranks first; none where `side` has no sampled
    /// valid action or the other half no sample of that one.
    fn next_value(&self, side: usize, mask: &ActionMask) -> Option<f64> {
        let (own, other) = (&self.halves[side], &self.halves[1 - side]);
        best_sampled(own, mask).filter(|&picked| other.samples[picked] > 0).map(|p| other.values[p])
    }
}

/// The valid action of highest value among those `half` has a sample of.
fn best_sampled(half: &Half, mask: &ActionMask) -> Option<usize> {
    (0..ACTION_COUNT)
        .filter(|&i| mask[i] && half.samples[i] > 0)
        .max_by(|&a, &b| half.values[a].total_cmp(&half.values[b]).then(b.cmp(&a)))
}

#[derive(Debug, Error)]
pub enum TabularError {
    #[error("a tabular learner has 1 to {MAX_FATIGUE_BINS} fatigue bins, not {0}")]
    Bins(u16),
    #[error("{path}: {reason}")]
    File { path: String, reason: String },
}

/// The half a transition belongs to, the same on every draw: a bit of a hash of where it starts
/// (the whole observation, the score included), its action and the point state it leads to. The
/// reward and the next score are left out, so that a state's won and lost points do not fall into
/// halves by their outcome where the same observation recurs (the fatigue-free game).
fn half_of(observation: &[f32], action: usize, next: &[f32]) -> usize {
    let mut next: Observation = next.try_into().expect("observations of 18 floats");
    point_phase_state(&mut next);
    let mut hasher = std::hash::DefaultHasher::new();
    for value in observation.iter().chain(&next) {
        value.to_bits().hash(&mut hasher);
    }
    action.hash(&mut hasher);
    (hasher.finish() & 1) as usize
}

/// Action values by point state and fatigue bins.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TabularQ {
    fatigue_bins: u16,
    cells: HashMap<CellKey, Cell>,
}

impl TabularQ {
    pub fn new(fatigue_bins: u16) -> Result<TabularQ, TabularError> {
        if !(1..=MAX_FATIGUE_BINS).contains(&fatigue_bins) {
            return Err(TabularError::Bins(fatigue_bins));
        }
        Ok(TabularQ { fatigue_bins, cells: HashMap::new() })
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

    /// The cell an observation falls in, as its key's numbers.
    pub fn key_of(&self, observation: &[f32]) -> Vec<u16> {
        self.key(observation).to_vec()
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
            let action = usize::try_from(batch.actions[i]).expect("action ids are 0 to 9");
            let side = half_of(row, action, next);
            let discount = f64::from(batch.discounts[i]);
            let next_value = if discount == 0.0 {
                0.0
            } else {
                let mask = mask.try_into().expect("masks of ten");
                match self.cells.get(&self.key(next)).and_then(|c| c.next_value(side, mask)) {
                    Some(value) => value,
                    // Not learned from until a sample reaches the next cell.
                    None => continue,
                }
            };
            let target = f64::from(batch.rewards[i]) + discount * next_value;
            self.cells.entry(self.key(row)).or_default().halves[side].learn(action, target);
        }
    }

    /// The valid action of highest value among those with a sample at each observation; where
    /// none has one, the phase's first valid action.
    pub fn choose(&self, observations: &[Observation]) -> Vec<Action> {
        observations
            .iter()
            .map(|o| {
                let (phase, _) = decision_of(o).expect("observations the rules make");
                let mut mask = phase.mask();
                if let Some(cell) = self.cells.get(&self.key(o)) {
                    let samples = cell.samples();
                    if mask.iter().zip(samples).any(|(&valid, n)| valid && n > 0) {
                        mask = std::array::from_fn(|i| mask[i] && samples[i] > 0);
                    }
                    return greedy_action(&cell.values().map(|v| v as f32), &mask);
                }
                greedy_action(&[0.0; ACTION_COUNT], &mask)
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
    use tennis_sim::{Match, MatchConfig, Situation};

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
    fn a_value_steps_by_n_to_the_minus_0_7_towards_each_target() {
        let mut half = Half::default();
        half.learn(4, 1.0);
        assert_eq!(half.values[4], 1.0, "the first step is the whole way");
        half.learn(4, -1.0);
        let second = 1.0 - 2.0 * 2f64.powf(-0.7);
        assert!((half.values[4] - second).abs() < 1e-12, "{}", half.values[4]);
        assert_eq!(half.samples[4], 2);
    }

    #[test]
    fn each_transition_keeps_to_one_half_and_plays_before_unsampled_actions() {
        let serve = Match::new(MatchConfig::evaluation(0.9), 5).unwrap();
        let observation = serve.observation();
        let first = serve.valid_actions()[0];
        let second = serve.valid_actions()[1];
        let mut table = TabularQ::new(10).unwrap();
        assert_eq!(table.choose(&[observation]), vec![first], "unvisited: the first valid action");
        // A point lost by the second serve: still played before the unsampled first one (0).
        table.learn(&one_row(&observation, second, -1.0, None));
        assert_eq!(table.choose(&[observation]), vec![second]);
        assert_eq!(table.cell(&observation).unwrap().0[second.id()], -1.0);
        // A transition drawn three times: all three samples in one half.
        for _ in 0..3 {
            table.learn(&one_row(&observation, first, 0.5, None));
        }
        let cell = &table.cells[&table.key(&observation)];
        let samples: Vec<u64> = cell.halves.iter().map(|h| h.samples[first.id()]).collect();
        assert!(samples == [3, 0] || samples == [0, 3], "{samples:?}");
        assert_eq!(table.choose(&[observation]), vec![first]);
        let mut elsewhere = observation;
        elsewhere[Feature::AgentFatigue.index()] = 0.95;
        assert_eq!(table.unvisited_share(&[observation, elsewhere]), 0.5);
        // A transition into a cell with no sample is not learned from.
        let tired = Situation { fatigue: [0.7, 0.7], ..Situation::default() };
        let unreached = Match::at(MatchConfig::evaluation(0.9), &tired, 1).unwrap();
        table.learn(&one_row(&elsewhere, first, 0.0, Some(&unreached)));
        assert_eq!(table.cells(), 1, "fatigue 0.95 is another bin, not reached");
    }

    #[test]
    fn a_half_bootstraps_from_the_other_halfs_value_of_its_own_best() {
        let serve = Match::new(MatchConfig::evaluation(0.9), 5).unwrap();
        let mask = serve.action_mask();
        let [a, b, _] = serve.valid_actions() else { panic!("three serves") };
        let mut next = Cell::default();
        // Half 0 ranks `a` first (0.9 against 0.1), half 1 values `a` at 0.2 and `b` at 0.8.
        next.halves[0].values[a.id()] = 0.9;
        next.halves[0].values[b.id()] = 0.1;
        next.halves[1].values[a.id()] = 0.2;
        next.halves[1].values[b.id()] = 0.8;
        for half in &mut next.halves {
            half.samples[a.id()] = 1;
            half.samples[b.id()] = 1;
        }
        assert_eq!(next.next_value(0, &mask), Some(0.2), "half 0 picks a, half 1 values it");
        assert_eq!(next.next_value(1, &mask), Some(0.1), "half 1 picks b, half 0 values it");
        // Unsampled actions are not ranked: half 0's only sampled one, a at -0.5, is its pick.
        next.halves[0].values[a.id()] = -0.5;
        next.halves[0].samples[b.id()] = 0;
        assert_eq!(next.next_value(0, &mask), Some(0.2));
        assert_eq!(next.next_value(1, &mask), None, "no sample of b in half 0: no value");
        next.halves[0].samples[a.id()] = 0;
        assert_eq!(next.next_value(0, &mask), None, "half 0 has no sample: no value");
    }

    /// A serve whose rally shot's four actions each win the point 45% of the time: every value
    /// is -0.1. Samples come from 400 scores (contexts), drawn in batches as a replay buffer draws
    /// them. The serve's value, bootstrapped from the rally shot's, must be -0.1 within 0.03 (a
    /// half bootstrapping from its own maximum over four noisy means read -0.034 here, 0.066 too
    /// high: tried, it fails).
    #[test]
    fn bootstrapping_from_noisy_equal_values_is_not_biased_upwards() {
        use rand::{Rng, SeedableRng};
        let config = MatchConfig::evaluation(0.9);
        let rally =
            Match::at(config, &Situation { rally_length: 1, ..Situation::default() }, 1).unwrap();
        let serve = Match::new(config, 1).unwrap();
        let at_score = |state: &Match, games: u16| {
            let mut observation = state.observation();
            observation[Feature::AgentGames.index()] = f32::from(games % 20);
            observation[Feature::OpponentGames.index()] = f32::from(games / 20);
            observation
        };
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(7);
        let mut table = TabularQ::new(1).unwrap();
        let end = [true; ACTION_COUNT];
        for _ in 0..400 {
            let mut batch = CpuBatch::with_capacity(64);
            for _ in 0..32 {
                let score = rng.random_range(0..400);
                let (from, to) = (at_score(&serve, score), at_score(&rally, score));
                batch.push(&from, Action::ServeFlatWide.id(), 0.0, &to, &rally.action_mask(), 1.0);
                let shot = rally.valid_actions()[rng.random_range(0..4)];
                let won = if rng.random_bool(0.45) { 1.0 } else { -1.0 };
                batch.push(&to, shot.id(), won, &to, &end, 0.0);
            }
            table.learn(&batch);
        }
        let (values, samples) = table.cell(&serve.observation()).unwrap();
        let served = values[Action::ServeFlatWide.id()];
        assert!(samples[Action::ServeFlatWide.id()] > 10_000);
        assert!((served + 0.1).abs() < 0.03, "the serve's value {served}");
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
