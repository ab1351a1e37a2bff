//! The replay buffer: a ring of transitions in contiguous arrays, sampled uniformly into a reused
//! batch without per-sample allocation.

use rand::Rng;
use tch::Tensor;
use tennis_dqn::{ActionMask, HostBatch};
use tennis_sim::{Observation, ACTION_COUNT, OBSERVATION_SIZE};

/// One transition as the actor saw it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transition {
    pub observation: Observation,
    pub action: u8,
    pub reward: f32,
    pub next_observation: Observation,
    pub next_mask: ActionMask,
    /// The match ended by the rules (a truncated match is not terminal: it is bootstrapped).
    pub terminated: bool,
}

#[derive(Debug)]
pub struct ReplayBuffer {
    capacity: usize,
    len: usize,
    next: usize,
    observations: Vec<f32>,
    actions: Vec<u8>,
    rewards: Vec<f32>,
    next_observations: Vec<f32>,
    next_masks: Vec<bool>,
    terminated: Vec<bool>,
}

impl ReplayBuffer {
    pub fn new(capacity: usize) -> ReplayBuffer {
        assert!(capacity > 0, "a replay buffer holds at least one transition");
        ReplayBuffer {
            capacity,
            len: 0,
            next: 0,
            observations: vec![0.0; capacity * OBSERVATION_SIZE],
            actions: vec![0; capacity],
            rewards: vec![0.0; capacity],
            next_observations: vec![0.0; capacity * OBSERVATION_SIZE],
            next_masks: vec![false; capacity * ACTION_COUNT],
            terminated: vec![false; capacity],
        }
    }

    pub fn len(&self) -> usize {
        self.len
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    pub fn capacity(&self) -> usize {
        self.capacity
    }

    /// Inserts a transition, overwriting the oldest once full.
    pub fn push(&mut self, t: &Transition) {
        let i = self.next;
        self.observations[i * OBSERVATION_SIZE..(i + 1) * OBSERVATION_SIZE]
            .copy_from_slice(&t.observation);
        self.next_observations[i * OBSERVATION_SIZE..(i + 1) * OBSERVATION_SIZE]
            .copy_from_slice(&t.next_observation);
        self.next_masks[i * ACTION_COUNT..(i + 1) * ACTION_COUNT].copy_from_slice(&t.next_mask);
        self.actions[i] = t.action;
        self.rewards[i] = t.reward;
        self.terminated[i] = t.terminated;
        self.next = (self.next + 1) % self.capacity;
        self.len = (self.len + 1).min(self.capacity);
    }

    fn row(&self, i: usize) -> Transition {
        let mut observation = [0.0; OBSERVATION_SIZE];
        observation
            .copy_from_slice(&self.observations[i * OBSERVATION_SIZE..(i + 1) * OBSERVATION_SIZE]);
        let mut next_observation = [0.0; OBSERVATION_SIZE];
        next_observation.copy_from_slice(
            &self.next_observations[i * OBSERVATION_SIZE..(i + 1) * OBSERVATION_SIZE],
        );
        let mut next_mask = [false; ACTION_COUNT];
        next_mask.copy_from_slice(&self.next_masks[i * ACTION_COUNT..(i + 1) * ACTION_COUNT]);
        Transition {
            observation,
            action: self.actions[i],
            reward: self.rewards[i],
            next_observation,
            next_mask,
            terminated: self.terminated[i],
        }
    }

    /// Fills `batch` with `rows` transitions drawn uniformly with replacement.
    pub fn sample_into(&self, rows: usize, rng: &mut impl Rng, batch: &mut HostBatch) {
        assert!(self.len > 0, "sampling an empty replay buffer");
        batch.clear();
        for _ in 0..rows {
            let i = rng.random_range(0..self.len);
            batch.push(
                &self.observations[i * OBSERVATION_SIZE..(i + 1) * OBSERVATION_SIZE],
                usize::from(self.actions[i]),
                self.rewards[i],
                &self.next_observations[i * OBSERVATION_SIZE..(i + 1) * OBSERVATION_SIZE],
                self.next_masks[i * ACTION_COUNT..(i + 1) * ACTION_COUNT]
                    .try_into()
                    .expect("ten flags"),
                self.terminated[i],
            );
        }
    }

    /// The contents, oldest first, as named tensors (for checkpoints).
    pub fn to_tensors(&self) -> Vec<(String, Tensor)> {
        let mut ordered = HostBatch::with_capacity(self.len);
        let start = if self.len < self.capacity { 0 } else { self.next };
        for k in 0..self.len {
            let t = self.row((start + k) % self.capacity);
            ordered.push(
                &t.observation,
                usize::from(t.action),
                t.reward,
                &t.next_observation,
                &t.next_mask,
                t.terminated,
            );
        }
        let batch = ordered.to_tensors(tch::Device::Cpu);
        vec![
            ("replay.observations".into(), batch.observations),
            ("replay.actions".into(), batch.actions),
            ("replay.rewards".into(), batch.rewards),
            ("replay.next_observations".into(), batch.next_observations),
            ("replay.next_masks".into(), batch.next_masks.to_kind(tch::Kind::Uint8)),
            ("replay.terminated".into(), batch.terminated),
        ]
    }

    /// Refills the buffer from `to_tensors` output.
    pub fn restore(
        &mut self,
        tensors: &std::collections::HashMap<String, Tensor>,
    ) -> Result<(), String> {
        let get = |name: &str| tensors.get(name).ok_or_else(|| format!("missing {name}"));
        let floats = |name: &str| -> Result<Vec<f32>, String> {
            Vec::<f32>::try_from(get(name)?.flatten(0, -1)).map_err(|e| format!("{name}: {e}"))
        };
        let observations = floats("replay.observations")?;
        let next_observations = floats("replay.next_observations")?;
        let rewards = floats("replay.rewards")?;
        let terminated = floats("replay.terminated")?;
        let actions = Vec::<i64>::try_from(get("replay.actions")?).map_err(|e| e.to_string())?;
        let masks = Vec::<u8>::try_from(get("replay.next_masks")?.flatten(0, -1))
            .map_err(|e| e.to_string())?;
        let rows = actions.len();
        if observations.len() != rows * OBSERVATION_SIZE
            || next_observations.len() != rows * OBSERVATION_SIZE
            || masks.len() != rows * ACTION_COUNT
            || rewards.len() != rows
            || terminated.len() != rows
        {
            return Err("replay tensors disagree in length".into());
        }
        *self = ReplayBuffer::new(self.capacity);
        for k in rows.saturating_sub(self.capacity)..rows {
            let mut t = Transition {
                observation: [0.0; OBSERVATION_SIZE],
                action: u8::try_from(actions[k]).map_err(|_| "action out of range")?,
                reward: rewards[k],
                next_observation: [0.0; OBSERVATION_SIZE],
                next_mask: [false; ACTION_COUNT],
                terminated: terminated[k] != 0.0,
            };
            t.observation
                .copy_from_slice(&observations[k * OBSERVATION_SIZE..(k + 1) * OBSERVATION_SIZE]);
            t.next_observation.copy_from_slice(
                &next_observations[k * OBSERVATION_SIZE..(k + 1) * OBSERVATION_SIZE],
            );
            for (flag, &m) in
                t.next_mask.iter_mut().zip(&masks[k * ACTION_COUNT..(k + 1) * ACTION_COUNT])
            {
                *flag = m != 0;
            }
            self.push(&t);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_xoshiro::Xoshiro256PlusPlus;
    use tennis_sim::Phase;

    fn transition(k: u32) -> Transition {
        Transition {
            observation: [k as f32; OBSERVATION_SIZE],
            action: (k % 10) as u8,
            reward: k as f32 * 0.5,
            next_observation: [k as f32 + 0.25; OBSERVATION_SIZE],
            next_mask: Phase::ALL[k as usize % 3].mask(),
            terminated: k.is_multiple_of(7),
        }
    }

    #[test]
    fn ring_overwrites_the_oldest() {
        let mut buffer = ReplayBuffer::new(5);
        for k in 0..8 {
            buffer.push(&transition(k));
        }
        assert_eq!(buffer.len(), 5);
        let held: Vec<f32> = (0..5).map(|i| buffer.row(i).observation[0]).collect();
        assert_eq!(held, vec![5.0, 6.0, 7.0, 3.0, 4.0]);
    }

    #[test]
    fn samples_are_whole_transitions_and_uniform() {
        let mut buffer = ReplayBuffer::new(100);
        for k in 0..50 {
            buffer.push(&transition(k));
        }
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(9);
        let mut batch = HostBatch::with_capacity(128);
        let mut counts = [0u32; 50];
        for _ in 0..200 {
            buffer.sample_into(128, &mut rng, &mut batch);
            assert_eq!(batch.len(), 128);
            for row in 0..128 {
                let k = batch.observations[row * OBSERVATION_SIZE] as u32;
                let expected = transition(k);
                assert_eq!(batch.actions[row], i64::from(expected.action));
                assert_eq!(batch.rewards[row], expected.reward);
                assert_eq!(batch.next_observations[row * OBSERVATION_SIZE], k as f32 + 0.25);
                assert_eq!(&batch.next_masks[row * 10..row * 10 + 10], &expected.next_mask);
                assert_eq!(batch.terminated[row] == 1.0, expected.terminated);
                counts[k as usize] += 1;
            }
        }
        // 25,600 draws over 50 slots: 512 expected each, standard error about 22.4.
        for &c in &counts {
            assert!((c as f64 - 512.0).abs() < 4.5 * 22.4, "{counts:?}");
        }
    }

    #[test]
    fn tensors_round_trip_in_age_order() {
        let mut buffer = ReplayBuffer::new(6);
        for k in 0..9 {
            buffer.push(&transition(k));
        }
        let tensors: std::collections::HashMap<String, Tensor> =
            buffer.to_tensors().into_iter().collect();
        let mut restored = ReplayBuffer::new(6);
        restored.restore(&tensors).unwrap();
        assert_eq!(restored.len(), 6);
        for i in 0..6 {
            assert_eq!(restored.row(i), transition(3 + i as u32));
        }
        restored.push(&transition(100));
        assert_eq!(restored.row(0), transition(100), "the oldest goes first");
    }
}
