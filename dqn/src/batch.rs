//! A batch of transitions, as CPU arrays the replay buffer fills without allocating and as the
//! tensors the autograd update takes.

use tch::{Device, Kind, Tensor};
use tennis_sim::{ACTION_COUNT, OBSERVATION_SIZE};

/// A batch of transitions as tensors.
pub struct Batch {
    pub observations: Tensor,
    pub actions: Tensor,
    pub rewards: Tensor,
    pub next_observations: Tensor,
    pub next_masks: Tensor,
    /// The factor on the next state's value in the target: gamma^k for a k-step transition, 0
    /// where the transition ends its episode (truncation does not: it is bootstrapped).
    pub discounts: Tensor,
}

/// A batch as CPU arrays, rows in order (what the replay buffer fills without allocating).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CpuBatch {
    pub observations: Vec<f32>,
    pub actions: Vec<i64>,
    pub rewards: Vec<f32>,
    pub next_observations: Vec<f32>,
    pub next_masks: Vec<bool>,
    pub discounts: Vec<f32>,
}

impl CpuBatch {
    pub fn with_capacity(rows: usize) -> CpuBatch {
        CpuBatch {
            observations: Vec::with_capacity(rows * OBSERVATION_SIZE),
            actions: Vec::with_capacity(rows),
            rewards: Vec::with_capacity(rows),
            next_observations: Vec::with_capacity(rows * OBSERVATION_SIZE),
            next_masks: Vec::with_capacity(rows * ACTION_COUNT),
            discounts: Vec::with_capacity(rows),
        }
    }

    pub fn clear(&mut self) {
        self.observations.clear();
        self.actions.clear();
        self.rewards.clear();
        self.next_observations.clear();
        self.next_masks.clear();
        self.discounts.clear();
    }

    pub fn len(&self) -> usize {
        self.actions.len()
    }

    pub fn is_empty(&self) -> bool {
        self.actions.is_empty()
    }

    pub fn push(
        &mut self,
        observation: &[f32],
        action: usize,
        reward: f32,
        next_observation: &[f32],
        next_mask: &[bool; ACTION_COUNT],
        discount: f32,
    ) {
        self.observations.extend_from_slice(observation);
        self.actions.push(action as i64);
        self.rewards.push(reward);
        self.next_observations.extend_from_slice(next_observation);
        self.next_masks.extend_from_slice(next_mask);
        self.discounts.push(discount);
    }

    /// Rows `rows` of this batch into `out` (cleared first; its allocations kept).
    pub fn rows_into(&self, rows: std::ops::Range<usize>, out: &mut CpuBatch) {
        let wide = rows.start * OBSERVATION_SIZE..rows.end * OBSERVATION_SIZE;
        out.clear();
        out.observations.extend_from_slice(&self.observations[wide.clone()]);
        out.next_observations.extend_from_slice(&self.next_observations[wide]);
        out.next_masks.extend_from_slice(
            &self.next_masks[rows.start * ACTION_COUNT..rows.end * ACTION_COUNT],
        );
        out.actions.extend_from_slice(&self.actions[rows.clone()]);
        out.rewards.extend_from_slice(&self.rewards[rows.clone()]);
        out.discounts.extend_from_slice(&self.discounts[rows]);
    }

    pub fn to_tensors(&self, device: Device) -> Batch {
        let rows = self.len() as i64;
        let obs = OBSERVATION_SIZE as i64;
        let masks: Vec<u8> = self.next_masks.iter().map(|&m| u8::from(m)).collect();
        Batch {
            observations: Tensor::from_slice(&self.observations)
                .view([rows, obs])
                .to_device(device),
            actions: Tensor::from_slice(&self.actions).to_device(device),
            rewards: Tensor::from_slice(&self.rewards).to_device(device),
            next_observations: Tensor::from_slice(&self.next_observations)
                .view([rows, obs])
                .to_device(device),
            next_masks: Tensor::from_slice(&masks)
                .view([rows, ACTION_COUNT as i64])
                .to_kind(Kind::Bool)
                .to_device(device),
            discounts: Tensor::from_slice(&self.discounts).to_device(device),
        }
    }
}
