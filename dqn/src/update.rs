//! The temporal-difference update and its ablations: Double-DQN targets (the online network picks
//! the next action, the target network values it), Huber loss, Adam, gradient-norm clip. Truncated
//! transitions are bootstrapped; only terminal ones are not.

use crate::adam::{clip_grad_norm, clip_grad_norm_host, Adam, AdamConfig};
use crate::host_update::{host_slice, HostUpdate};
use crate::network::{Architecture, QNetwork};
use crate::select::ActionMask;
use serde::{Deserialize, Serialize};
use tch::{Device, Kind, Reduction, Tensor};
use tennis_sim::{Action, ACTION_COUNT, OBSERVATION_SIZE};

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
    /// The discount: a k-step transition's next value counts gamma^k (the replay buffer gives
    /// each transition its factor).
    pub gamma: f64,
    pub adam: AdamConfig,
    pub max_grad_norm: f64,
    /// Smooth-L1 threshold (PyTorch's default 1.0).
    pub huber_beta: f64,
    pub next_actions: NextActions,
    /// Advantage learning (Bellemare et al. 2016): the target loses
    /// `alpha * (max_b Q'(s, b) - Q'(s, a))`, by the target network, which widens the gap between
    /// the best action and the others by 1 / (1 - alpha) without changing which is best. 0: off.
    pub advantage_learning: f64,
    /// Observations scaled to about [0, 1] at the network's input (`Architecture::ScaledDueling`).
    pub scaled_inputs: bool,
}

impl UpdateConfig {
    /// The network the algorithm trains.
    pub fn architecture(&self) -> Architecture {
        match (self.algorithm.architecture(), self.scaled_inputs) {
            (Architecture::Dueling, true) => Architecture::ScaledDueling,
            (architecture, _) => architecture,
        }
    }

    pub fn validate(&self) -> Result<(), String> {
        if self.scaled_inputs && !self.algorithm.architecture().is_dueling() {
            return Err("scaled inputs are a variant of the dueling network".into());
        }
        if !(0.0..=1.0).contains(&self.gamma) {
            return Err(format!("gamma {} must lie in [0, 1]", self.gamma));
        }
        if !(0.0..1.0).contains(&self.advantage_learning) {
            return Err(format!(
                "advantage learning {} must lie in [0, 1)",
                self.advantage_learning
            ));
        }
        if !(self.adam.learning_rate > 0.0 && self.adam.learning_rate.is_finite()) {
            return Err(format!("learning rate {} must be positive", self.adam.learning_rate));
        }
        if self.advantage_learning > 0.0 && !self.algorithm.uses_target_network() {
            return Err("advantage learning needs a target network".into());
        }
        Ok(())
    }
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
            advantage_learning: 0.0,
            scaled_inputs: false,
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
    /// The factor on the next state's value in the target: gamma^k for a k-step transition, 0
    /// where the transition ends its episode (truncation does not: it is bootstrapped).
    pub discounts: Tensor,
}

/// A batch as host arrays, rows in order (what the replay buffer fills without allocating).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct HostBatch {
    pub observations: Vec<f32>,
    pub actions: Vec<i64>,
    pub rewards: Vec<f32>,
    pub next_observations: Vec<f32>,
    pub next_masks: Vec<bool>,
    pub discounts: Vec<f32>,
}

impl HostBatch {
    pub fn with_capacity(rows: usize) -> HostBatch {
        HostBatch {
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
        next_mask: &ActionMask,
        discount: f32,
    ) {
        self.observations.extend_from_slice(observation);
        self.actions.push(action as i64);
        self.rewards.push(reward);
        self.next_observations.extend_from_slice(next_observation);
        self.next_masks.extend_from_slice(next_mask);
        self.discounts.push(discount);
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
    /// d(loss)/d(online parameters), flat, reused by every update.
    gradient: Tensor,
    /// Row `a`: the valid-action mask of the phase that action `a` belongs to.
    phase_masks: Tensor,
    /// The hand-written update's buffers, for networks on the CPU.
    host: Option<HostUpdate>,
}

impl Trainer {
    /// Fresh networks initialised from `seed`; the target network starts as a copy of the online
    /// one.
    pub fn new(config: UpdateConfig, seed: u64, device: Device) -> Trainer {
        let online = QNetwork::new(config.architecture(), seed, device);
        let target = config.algorithm.uses_target_network().then(|| {
            let mut target = QNetwork::zeros(config.architecture(), device);
            target.copy_from(&online);
            target
        });
        let optimizer = Adam::new(config.adam, online.parameters());
        let gradient = online.parameters().zeros_like();
        let masks: Vec<bool> =
            Action::ALL.iter().flat_map(|action| action.phase().mask()).collect();
        let phase_masks = Tensor::from_slice(&masks)
            .view([ACTION_COUNT as i64, ACTION_COUNT as i64])
            .to_device(device);
        let host = (device == Device::Cpu)
            .then(|| HostUpdate::new(config.architecture(), online.layout()));
        Trainer { config, online, target, optimizer, gradient, phase_masks, host }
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

    /// The soft target update (Polyak averaging): target += tau (online - target).
    pub fn soft_update_target(&mut self, tau: f64) {
        if let Some(target) = &mut self.target {
            tch::no_grad(|| {
                let _ = target.parameters().shallow_clone().lerp_(self.online.parameters(), tau);
            });
        }
    }

    /// The advantage-learning term of each row: `alpha * (max_b Q'(s, b) - Q'(s, a))` over the
    /// valid actions of the row's state (the phase of the action taken), by the target network.
    fn action_gap_penalty(&self, batch: &Batch, alpha: f64) -> Tensor {
        let target = self.target.as_ref().expect("validated: advantage learning has a target");
        let q = target.forward(&batch.observations);
        let masks = self.phase_masks.index_select(0, &batch.actions);
        let best = q.masked_fill(&masks.logical_not(), f64::NEG_INFINITY).amax(1, false);
        let taken = q.gather(1, &batch.actions.unsqueeze(1), false).squeeze_dim(1);
        (best - taken) * alpha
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

    /// One gradient step on a host batch: on the CPU by the hand-written update (`host_update`),
    /// elsewhere by `update` on the batch's tensors. The two agree within float rounding.
    pub fn update_host(&mut self, batch: &HostBatch) -> UpdateStats {
        let Some(host) = &mut self.host else {
            let tensors = batch.to_tensors(self.online.device());
            return self.update(&tensors);
        };
        // SAFETY: the online and target parameters and the gradient are three distinct buffers
        // this trainer owns; nothing else reads or writes them during the step.
        let (online, target, gradient) = unsafe {
            (
                host_slice(self.online.parameters()),
                self.target.as_ref().map(|t| &*host_slice(t.parameters())),
                host_slice(&self.gradient),
            )
        };
        let loss = host.loss_and_gradient(&self.config, online, target, batch, gradient);
        let grad_norm = clip_grad_norm_host(gradient, self.config.max_grad_norm);
        self.optimizer.step_host(online, gradient);
        UpdateStats { loss, grad_norm }
    }

    /// One gradient step on a batch: Huber loss between Q(s, a) and the bootstrapped targets,
    /// its gradient by the network's own backward pass, clip, Adam.
    pub fn update(&mut self, batch: &Batch) -> UpdateStats {
        tch::no_grad(|| {
            let bootstrap = self.next_values(batch) * &batch.discounts;
            let mut targets = &batch.rewards + bootstrap;
            let alpha = self.config.advantage_learning;
            if alpha > 0.0 {
                targets -= self.action_gap_penalty(batch, alpha);
            }
            let saved = self.online.forward_saving(&batch.observations);
            let actions = batch.actions.unsqueeze(1);
            let predicted = saved.q_values.gather(1, &actions, false).squeeze_dim(1);
            let beta = self.config.huber_beta;
            let loss = predicted.smooth_l1_loss(&targets, Reduction::Mean, beta);
            // d(mean smooth-L1)/d(predicted) = clamp((predicted - target) / beta, -1, 1) / B.
            let rows = predicted.size()[0] as f64;
            let loss_gradient = ((&predicted - &targets) / beta).clamp(-1.0, 1.0) / rows;
            let q_gradient =
                saved.q_values.zeros_like().scatter(1, &actions, &loss_gradient.unsqueeze(1));
            self.online.backward(&saved, &q_gradient, &self.gradient);
            let grad_norm = clip_grad_norm(&mut self.gradient, self.config.max_grad_norm);
            let mut parameters = self.online.parameters().shallow_clone();
            self.optimizer.step(&mut parameters, &self.gradient);
            UpdateStats { loss: loss.double_value(&[]), grad_norm: grad_norm.double_value(&[]) }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::network::reference::reference_forward;
    use tennis_sim::Phase;

    fn batch(rows: usize) -> HostBatch {
        let mut host = HostBatch::with_capacity(rows);
        for row in 0..rows {
            let observation: Vec<f32> =
                (0..OBSERVATION_SIZE).map(|i| ((row * 7 + i * 3) % 5) as f32).collect();
            let next: Vec<f32> =
                (0..OBSERVATION_SIZE).map(|i| ((row * 5 + i) % 4) as f32).collect();
            let phase = Phase::ALL[row % 3];
            let action = phase.actions()[row % phase.actions().len()].id();
            host.push(
                &observation,
                action,
                (row % 5) as f32 - 1.5,
                &next,
                &Phase::ALL[(row + 1) % 3].mask(),
                if row % 9 == 0 { 0.0 } else { 0.99 },
            );
        }
        host
    }

    /// The same update written with autograd and libtorch's optimiser pieces, for comparison.
    fn reference_update(trainer: &Trainer, batch: &Batch) -> (f64, Tensor) {
        let targets =
            tch::no_grad(|| &batch.rewards + trainer.next_values(batch) * &batch.discounts);
        let parameters = trainer.online.parameters().detach().copy().set_requires_grad(true);
        let q = reference_forward(&trainer.online, &parameters, &batch.observations);
        let predicted = q.gather(1, &batch.actions.unsqueeze(1), false).squeeze_dim(1);
        let loss = predicted.smooth_l1_loss(&targets, Reduction::Mean, 1.0);
        loss.backward();
        (loss.double_value(&[]), parameters.grad())
    }

    #[test]
    fn update_follows_autograd_for_every_algorithm() {
        for algorithm in
            [Algorithm::DuelingDouble, Algorithm::Double, Algorithm::Dueling, Algorithm::Dqn]
        {
            let mut trainer =
                Trainer::new(UpdateConfig { algorithm, ..UpdateConfig::default() }, 4, Device::Cpu);
            let host = batch(128);
            let tensors = host.to_tensors(Device::Cpu);
            let before = trainer.online.parameters().copy();
            let (reference_loss, reference_gradient) = reference_update(&trainer, &tensors);
            let stats = trainer.update(&tensors);
            assert!(
                (stats.loss - reference_loss).abs() < 1e-5 * reference_loss.max(1.0),
                "{algorithm:?}"
            );
            let norm = reference_gradient.norm().double_value(&[]);
            assert!(
                (stats.grad_norm - norm).abs() < 1e-4 * norm.max(1e-3),
                "{algorithm:?}: {} vs {norm}",
                stats.grad_norm
            );
            // Adam's first step moves every parameter with a non-zero gradient by about the
            // learning rate, against the sign of its gradient.
            let moved = trainer.online.parameters() - &before;
            let agree = (moved.sign() * reference_gradient.sign()).le(0.0).all().int64_value(&[]);
            assert_eq!(agree, 1, "{algorithm:?}: a parameter moved along its gradient");
            assert!(moved.abs().max().double_value(&[]) <= 5e-4 * 1.0001);
            assert_eq!(trainer.updates(), 1);
        }
    }

    #[test]
    fn the_target_discounts_the_next_value_by_the_transitions_own_factor() {
        let mut trainer = Trainer::new(UpdateConfig::default(), 5, Device::Cpu);
        let mut host = batch(3);
        host.discounts = vec![0.0, 0.99, 0.5];
        let tensors = host.to_tensors(Device::Cpu);
        let next = tch::no_grad(|| trainer.next_values(&tensors));
        let (reference_loss, _) = reference_update(&trainer, &tensors);
        let targets: Vec<f64> = (0..3)
            .map(|i| {
                f64::from(host.rewards[i])
                    + next.double_value(&[i as i64]) * f64::from(host.discounts[i])
            })
            .collect();
        assert_eq!(targets[0], f64::from(host.rewards[0]), "a done transition is not bootstrapped");
        assert!(next.double_value(&[1]) != 0.0 && next.double_value(&[2]) != 0.0);
        let q = tch::no_grad(|| trainer.online.forward(&tensors.observations));
        let loss: f64 = (0..3)
            .map(|i| {
                let d = (q.double_value(&[i as i64, host.actions[i]]) - targets[i]).abs();
                if d < 1.0 {
                    0.5 * d * d
                } else {
                    d - 0.5
                }
            })
            .sum::<f64>()
            / 3.0;
        assert!((reference_loss - loss).abs() < 1e-5, "{reference_loss} vs {loss}");
        assert!((trainer.update(&tensors).loss - loss).abs() < 1e-5);
    }

    #[test]
    fn next_actions_valid_or_all() {
        let tensors = batch(64).to_tensors(Device::Cpu);
        for algorithm in [Algorithm::DuelingDouble, Algorithm::Dueling, Algorithm::Dqn] {
            // The same seed gives both trainers the same initial weights.
            let trainer = |next_actions| {
                Trainer::new(
                    UpdateConfig { algorithm, next_actions, ..UpdateConfig::default() },
                    6,
                    Device::Cpu,
                )
            };
            let (valid, all) = (trainer(NextActions::Valid), trainer(NextActions::All));
            assert_eq!(valid.online.to_flat_vec(), all.online.to_flat_vec());
            let values_valid = tch::no_grad(|| valid.next_values(&tensors));
            let values_all = tch::no_grad(|| all.next_values(&tensors));
            let differs = values_all.ne_tensor(&values_valid).any().int64_value(&[]) == 1;
            assert!(differs, "{algorithm:?}: masking changed nothing");
            // A maximum over all ten actions is never lower; Double's value is the target's Q at
            // the online network's argmax, which may be lower or higher.
            if algorithm != Algorithm::DuelingDouble {
                assert_eq!(values_all.ge_tensor(&values_valid).all().int64_value(&[]), 1);
            }
        }
    }

    /// The largest absolute difference between two float tensors.
    fn max_difference(a: &Tensor, b: &Tensor) -> f64 {
        (a - b).abs().max().double_value(&[])
    }

    #[test]
    fn the_host_update_follows_the_tensor_update() {
        let cases = [
            (Algorithm::DuelingDouble, 0.0, false, NextActions::Valid),
            (Algorithm::DuelingDouble, 0.9, false, NextActions::Valid),
            (Algorithm::DuelingDouble, 0.9, true, NextActions::Valid),
            (Algorithm::Double, 0.0, false, NextActions::All),
            (Algorithm::Dueling, 0.5, false, NextActions::Valid),
            (Algorithm::Dqn, 0.0, false, NextActions::Valid),
        ];
        for (algorithm, advantage_learning, scaled_inputs, next_actions) in cases {
            let config = UpdateConfig {
                algorithm,
                advantage_learning,
                scaled_inputs,
                next_actions,
                ..UpdateConfig::default()
            };
            let case = format!("{config:?}");
            let mut host = Trainer::new(config, 4, Device::Cpu);
            let mut tensors = Trainer::new(config, 4, Device::Cpu);
            for step in 0..30 {
                let mut batch = batch(96);
                // Rewards change with the step so that the targets move.
                for r in &mut batch.rewards {
                    *r += (step % 7) as f32 * 0.3;
                }
                let a = host.update_host(&batch);
                let b = tensors.update(&batch.to_tensors(Device::Cpu));
                assert!(
                    (a.loss - b.loss).abs() < 1e-5 * b.loss.max(1.0),
                    "{case} step {step}: loss {} vs {}",
                    a.loss,
                    b.loss
                );
                assert!(
                    (a.grad_norm - b.grad_norm).abs() < 1e-4 * b.grad_norm.max(1e-3),
                    "{case} step {step}: gradient norm {} vs {}",
                    a.grad_norm,
                    b.grad_norm
                );
                if step == 0 {
                    // The same clipped gradient, element by element.
                    let scale = tensors.gradient.abs().max().double_value(&[]);
                    let gap = max_difference(&host.gradient, &tensors.gradient);
                    assert!(
                        gap < 1e-5 * scale,
                        "{case}: gradients differ by {gap} (scale {scale})"
                    );
                }
                if step % 10 == 9 {
                    host.sync_target();
                    tensors.sync_target();
                }
            }
            // 30 Adam steps of at most 5e-4 each: the parameters agree far inside one step.
            let gap = max_difference(host.online.parameters(), tensors.online.parameters());
            assert!(gap < 5e-5, "{case}: parameters differ by {gap} after 30 steps");
            assert_eq!(host.updates(), 30);
            let (m, v, _) = host.optimizer.state();
            let (m_ref, v_ref, _) = tensors.optimizer.state();
            assert!(max_difference(m, m_ref) < 1e-6 && max_difference(v, v_ref) < 1e-7, "{case}");
        }
    }
}
