//! The temporal-difference update and its ablations: Double-DQN targets (the online network picks
//! the next action, the target network values it), Huber loss, Adam, gradient-norm clip. Truncated
//! transitions are bootstrapped; only terminal ones are not.

use crate::adam::{clip_grad_norm, Adam, AdamConfig};
use crate::network::{Architecture, QNetwork};
use crate::select::ActionMask;
use serde::{Deserialize, Serialize};
use tch::{Device, Kind, Reduction, Tensor};
use tennis_sim::{ACTION_COUNT, OBSERVATION_SIZE};

/// The algorithms of the paper's ablations.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Algorithm {
    /// Dueling network, Double-DQN targets from a target network (the paper's method).
    DuelingDouble,
    /// Plain network, Double-DQN targets.
    Double,
    /// Dueling network, max over the target network's Q-values.
    Dueling,
    /// Plain network, no target network: max over the online network's own Q-values.
    Dqn,
}

impl Algorithm {
    pub fn architecture(self) -> Architecture {
        match self {
            Algorithm::DuelingDouble | Algorithm::Dueling => Architecture::Dueling,
            Algorithm::Double | Algorithm::Dqn => Architecture::Plain,
        }
    }

    pub fn uses_target_network(self) -> bool {
        self != Algorithm::Dqn
    }

    pub fn name(self) -> &'static str {
        match self {
            Algorithm::DuelingDouble => "dueling-double",
            Algorithm::Double => "double",
            Algorithm::Dueling => "dueling",
            Algorithm::Dqn => "dqn",
        }
    }
}

impl std::str::FromStr for Algorithm {
    type Err = String;
    fn from_str(s: &str) -> Result<Algorithm, String> {
        [Algorithm::DuelingDouble, Algorithm::Double, Algorithm::Dueling, Algorithm::Dqn]
            .into_iter()
            .find(|a| a.name() == s)
            .ok_or_else(|| {
                format!("unknown algorithm {s:?} (dueling-double, double, dueling, dqn)")
            })
    }
}

/// Which actions the next-state maximisation runs over.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum NextActions {
    /// The next state's valid actions (default).
    Valid,
    /// All ten actions, as the paper's code did.
    All,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct UpdateConfig {
    pub algorithm: Algorithm,
    pub gamma: f64,
    pub adam: AdamConfig,
    pub max_grad_norm: f64,
    /// Smooth-L1 threshold (PyTorch's default 1.0).
    pub huber_beta: f64,
    pub next_actions: NextActions,
}

impl Default for UpdateConfig {
    fn default() -> UpdateConfig {
        UpdateConfig {
            algorithm: Algorithm::DuelingDouble,
            gamma: 0.99,
            adam: AdamConfig::default(),
            max_grad_norm: 1.0,
            huber_beta: 1.0,
            next_actions: NextActions::Valid,
        }
    }
}

/// A batch of transitions as tensors.
pub struct Batch {
    pub observations: Tensor,
    pub actions: Tensor,
    pub rewards: Tensor,
    pub next_observations: Tensor,
    pub next_masks: Tensor,
    /// 1 where the transition ended the match by the rules, else 0 (truncation is not terminal).
    pub terminated: Tensor,
}

/// A batch as host arrays, rows in order (what the replay buffer fills without allocating).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct HostBatch {
    pub observations: Vec<f32>,
    pub actions: Vec<i64>,
    pub rewards: Vec<f32>,
    pub next_observations: Vec<f32>,
    pub next_masks: Vec<bool>,
    pub terminated: Vec<f32>,
}

impl HostBatch {
    pub fn with_capacity(rows: usize) -> HostBatch {
        HostBatch {
            observations: Vec::with_capacity(rows * OBSERVATION_SIZE),
            actions: Vec::with_capacity(rows),
            rewards: Vec::with_capacity(rows),
            next_observations: Vec::with_capacity(rows * OBSERVATION_SIZE),
            next_masks: Vec::with_capacity(rows * ACTION_COUNT),
            terminated: Vec::with_capacity(rows),
        }
    }

    pub fn clear(&mut self) {
        self.observations.clear();
        self.actions.clear();
        self.rewards.clear();
        self.next_observations.clear();
        self.next_masks.clear();
        self.terminated.clear();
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
        next_mask: &ActionMask,
        terminated: bool,
    ) {
        self.observations.extend_from_slice(observation);
        self.actions.push(action as i64);
        self.rewards.push(reward);
        self.next_observations.extend_from_slice(next_observation);
        self.next_masks.extend_from_slice(next_mask);
        self.terminated.push(if terminated { 1.0 } else { 0.0 });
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
            terminated: Tensor::from_slice(&self.terminated).to_device(device),
        }
    }
}

/// What one update reports.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UpdateStats {
    pub loss: f64,
    pub grad_norm: f64,
}

/// The online network, the target network (if the algorithm has one) and the optimiser.
#[derive(Debug)]
pub struct Trainer {
    config: UpdateConfig,
    online: QNetwork,
    target: Option<QNetwork>,
    optimizer: Adam,
}

impl Trainer {
    /// Fresh networks (seed libtorch first for reproducible initial weights); the target network
    /// starts as a copy of the online one.
    pub fn new(config: UpdateConfig, device: Device) -> Trainer {
        let mut online = QNetwork::new(config.algorithm.architecture(), device);
        online.set_trainable(true);
        let target = config.algorithm.uses_target_network().then(|| {
            let mut target = QNetwork::new(config.algorithm.architecture(), device);
            target.copy_from(&online);
            target
        });
        let optimizer = Adam::new(config.adam, online.parameters());
        Trainer { config, online, target, optimizer }
    }

    pub fn config(&self) -> &UpdateConfig {
        &self.config
    }

    pub fn online(&self) -> &QNetwork {
        &self.online
    }

    pub fn target(&self) -> Option<&QNetwork> {
        self.target.as_ref()
    }

    pub fn optimizer(&self) -> &Adam {
        &self.optimizer
    }

    /// Parts for restoring a checkpoint.
    pub fn parts_mut(&mut self) -> (&mut QNetwork, Option<&mut QNetwork>, &mut Adam) {
        (&mut self.online, self.target.as_mut(), &mut self.optimizer)
    }

    /// Gradient steps taken.
    pub fn updates(&self) -> u64 {
        self.optimizer.steps()
    }

    /// The hard target update: copy the online weights into the target network.
    pub fn sync_target(&mut self) {
        if let Some(target) = &mut self.target {
            target.copy_from(&self.online);
        }
    }

    fn masked(&self, q: Tensor, masks: &Tensor) -> Tensor {
        match self.config.next_actions {
            NextActions::Valid => q.masked_fill(&masks.logical_not(), f64::NEG_INFINITY),
            NextActions::All => q,
        }
    }

    /// The bootstrap value of each next state under the configured algorithm.
    fn next_values(&self, batch: &Batch) -> Tensor {
        let next = &batch.next_observations;
        match (self.config.algorithm, &self.target) {
            (Algorithm::DuelingDouble | Algorithm::Double, Some(target)) => {
                let chosen =
                    self.masked(self.online.forward(next), &batch.next_masks).argmax(1, true);
                target.forward(next).gather(1, &chosen, false).squeeze_dim(1)
            }
            (Algorithm::Dueling, Some(target)) => {
                self.masked(target.forward(next), &batch.next_masks).amax(1, false)
            }
            (Algorithm::Dqn, None) => {
                self.masked(self.online.forward(next), &batch.next_masks).amax(1, false)
            }
            (algorithm, target) => {
                unreachable!("{algorithm:?} with target network: {}", target.is_some())
            }
        }
    }

    /// One gradient step on a batch.
    pub fn update(&mut self, batch: &Batch) -> UpdateStats {
        let targets = tch::no_grad(|| {
            let bootstrap = self.next_values(batch) * (1.0 - &batch.terminated) * self.config.gamma;
            &batch.rewards + bootstrap
        });
        let predicted = self
            .online
            .forward(&batch.observations)
            .gather(1, &batch.actions.unsqueeze(1), false)
            .squeeze_dim(1);
        let loss = predicted.smooth_l1_loss(&targets, Reduction::Mean, self.config.huber_beta);
        let mut parameters = self.online.parameters().shallow_clone();
        parameters.zero_grad();
        loss.backward();
        let grad_norm = clip_grad_norm(&parameters, self.config.max_grad_norm);
        self.optimizer.step(&mut parameters);
        UpdateStats { loss: loss.double_value(&[]), grad_norm: grad_norm.double_value(&[]) }
    }
}
