//! The temporal-difference update: Double-DQN targets (the online network picks the next action,
//! the target network values it) with advantage learning, Huber loss, the gradient-norm clip and
//! Adam. Truncated transitions are bootstrapped; only terminal ones are not. Two routes take the
//! same step: `autograd`, written below with libtorch's autograd on any device (the reference, and
//! the route on a GPU), and `kernels`, the hand-written CPU kernels of `kernels.rs` (the fast route
//! on the CPU, tested against the reference).

use crate::adam::{clip_grad_norm, clip_grad_norm_cpu, Adam};
use crate::batch::{Batch, CpuBatch};
use crate::config::{AdvantageGap, Algorithm, NextActions, UpdateConfig, HUBER_BETA};
use crate::cpu::cpu_slice;
use crate::kernels::KernelUpdate;
use crate::network::QNetwork;
use serde::{Deserialize, Serialize};
use tch::{Device, Reduction, Tensor};
use tennis_sim::{Action, ACTION_COUNT};

/// Which code takes the gradient step.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum UpdateRoute {
    /// The hand-written CPU kernels (the CPU's default).
    Kernels,
    /// libtorch's autograd on the networks' device (any device; a GPU's only route).
    Autograd,
}

impl UpdateRoute {
    pub fn name(self) -> &'static str {
        match self {
            UpdateRoute::Kernels => "kernels",
            UpdateRoute::Autograd => "autograd",
        }
    }

    /// The route a device takes unless one is chosen: the CPU kernels on the CPU.
    pub fn default_for(device: Device) -> UpdateRoute {
        if device == Device::Cpu {
            UpdateRoute::Kernels
        } else {
            UpdateRoute::Autograd
        }
    }
}

impl std::str::FromStr for UpdateRoute {
    type Err = String;
    fn from_str(s: &str) -> Result<UpdateRoute, String> {
        [UpdateRoute::Kernels, UpdateRoute::Autograd]
            .into_iter()
            .find(|r| r.name() == s)
            .ok_or_else(|| format!("unknown update route {s:?} (kernels or autograd)"))
    }
}

/// Where the networks live, which route updates them, and over how many threads the kernels route
/// splits a batch (each takes a contiguous share of the rows, forward and backward, and their
/// gradients are summed, weighted by rows: the same step up to the order of the additions).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Compute {
    pub device: Device,
    pub route: UpdateRoute,
    pub kernel_threads: usize,
}

impl Compute {
    /// `cpu`, `cuda` or `cuda:N`, and the route (the device's default if none is given). A device
    /// this machine lacks, or the kernels route off the CPU, is an error.
    pub fn parse(device: &str, route: Option<UpdateRoute>) -> Result<Compute, String> {
        let device = match device {
            "cpu" => Device::Cpu,
            "cuda" => Device::Cuda(0),
            other => match other.strip_prefix("cuda:").map(str::parse::<usize>) {
                Some(Ok(index)) => Device::Cuda(index),
                _ => return Err(format!("unknown device {other:?} (cpu, cuda or cuda:N)")),
            },
        };
        if let Device::Cuda(index) = device {
            let available = tch::Cuda::device_count();
            if index as i64 >= available {
                return Err(format!(
                    "no CUDA device {index}: this libtorch sees {available} (build with \
                     TENNIS_RL_CUDA=1 for the CUDA wheel)"
                ));
            }
        }
        let route = route.unwrap_or(UpdateRoute::default_for(device));
        if route == UpdateRoute::Kernels && device != Device::Cpu {
            return Err("the kernels route runs on the CPU only (--update autograd)".into());
        }
        Ok(Compute { device, route, kernel_threads: 1 })
    }
}

impl Default for Compute {
    fn default() -> Compute {
        Compute { device: Device::Cpu, route: UpdateRoute::Kernels, kernel_threads: 1 }
    }
}

/// The kernels route's batch split over threads: this thread's share of the rows, and the others,
/// each computed on a thread of the split's own pool (started once, asleep between steps).
#[derive(Debug)]
struct KernelSplit {
    share: CpuBatch,
    helpers: Vec<Helper>,
    pool: rayon::ThreadPool,
}

/// One more thread of the kernels route: its update's buffers, its share of the batch, and what
/// its share gave.
#[derive(Debug)]
struct Helper {
    update: KernelUpdate,
    share: CpuBatch,
    gradient: Vec<f32>,
    td_errors: Vec<f32>,
    loss: f64,
}

impl Helper {
    fn new(update: KernelUpdate) -> Helper {
        Helper {
            update,
            share: CpuBatch::default(),
            gradient: Vec::new(),
            td_errors: Vec::new(),
            loss: 0.0,
        }
    }
}

impl KernelSplit {
    /// The kernels step over `1 + helpers` threads: this one (by `kernels`) takes the first share of
    /// the rows, each helper the next, each its loss and mean gradient over its rows; then the
    /// gradients and losses are summed weighted by rows (the mean over the batch) and the TD
    /// errors joined in row order. Returns the batch's loss.
    fn step(
        &mut self,
        kernels: &mut KernelUpdate,
        config: &UpdateConfig,
        (online, target): (&[f32], Option<&[f32]>),
        batch: &CpuBatch,
        gradient: &mut [f32],
        td_errors: &mut Vec<f32>,
    ) -> f64 {
        let KernelSplit { share: first, helpers, pool } = self;
        let rows = batch.len();
        let parts = helpers.len() + 1;
        let bounds: Vec<usize> = (0..=parts).map(|i| i * rows / parts).collect();
        batch.rows_into(bounds[0]..bounds[1], first);
        for (i, helper) in helpers.iter_mut().enumerate() {
            batch.rows_into(bounds[i + 1]..bounds[i + 2], &mut helper.share);
            helper.gradient.resize(gradient.len(), 0.0);
        }
        let loss = pool.in_place_scope(|scope| {
            for helper in helpers.iter_mut() {
                scope.spawn(move |_| {
                    helper.loss = helper.update.loss_and_gradient(
                        config,
                        online,
                        target,
                        &helper.share,
                        &mut helper.gradient,
                        &mut helper.td_errors,
                    );
                });
            }
            kernels.loss_and_gradient(config, online, target, first, gradient, td_errors)
        });
        let weight = |share: &CpuBatch| share.len() as f32 / rows as f32;
        let own = weight(first);
        gradient.iter_mut().for_each(|g| *g *= own);
        let mut total = loss * f64::from(own);
        for helper in helpers.iter() {
            let share = weight(&helper.share);
            for (g, h) in gradient.iter_mut().zip(&helper.gradient) {
                *g += share * h;
            }
            total += helper.loss * f64::from(share);
            td_errors.extend_from_slice(&helper.td_errors);
        }
        total
    }
}

/// What one update reports.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UpdateStats {
    pub loss: f64,
    pub grad_norm: f64,
}

/// The online network, the target network (if the algorithm has one), the optimiser and the
/// route that updates them.
#[derive(Debug)]
pub struct Trainer {
    config: UpdateConfig,
    compute: Compute,
    online: QNetwork,
    target: Option<QNetwork>,
    optimizer: Adam,
    /// The last step's clipped d(loss)/d(online parameters), flat.
    gradient: Tensor,
    /// Row `a`: the valid-action mask of the phase that action `a` belongs to.
    phase_masks: Tensor,
    /// The kernels route's buffers (the kernels route only).
    kernels: Option<KernelUpdate>,
    /// The kernels route's split of each batch over threads (none: one thread).
    split: Option<KernelSplit>,
    /// The last step's absolute TD error of each row.
    td_errors: Vec<f32>,
}

impl Trainer {
    /// Fresh networks initialised from `seed` on the compute's device; the target network starts
    /// as a copy of the online one.
    pub fn new(config: UpdateConfig, seed: u64, compute: Compute) -> Trainer {
        let device = compute.device;
        assert!(
            compute.route == UpdateRoute::Autograd || device == Device::Cpu,
            "the kernels route runs on the CPU"
        );
        let mut online = QNetwork::new(config.shape(), seed, device);
        if let Some(factor) = config.output_init.factor() {
            online.scale_output_layers(factor);
        }
        let target = config.algorithm.uses_target_network().then(|| {
            let mut target = QNetwork::zeros(config.shape(), device);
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
        let kernels = (compute.route == UpdateRoute::Kernels)
            .then(|| KernelUpdate::new(config.shape(), online.layout()));
        let split = (kernels.is_some() && compute.kernel_threads > 1).then(|| KernelSplit {
            share: CpuBatch::default(),
            helpers: (1..compute.kernel_threads)
                .map(|_| Helper::new(KernelUpdate::new(config.shape(), online.layout())))
                .collect(),
            pool: rayon::ThreadPoolBuilder::new()
                .num_threads(compute.kernel_threads - 1)
                .thread_name(|i| format!("update-helper-{i}"))
                .build()
                .expect("the update's helper threads start"),
        });
        Trainer {
            config,
            compute,
            online,
            target,
            optimizer,
            gradient,
            phase_masks,
            kernels,
            split,
            td_errors: Vec::new(),
        }
    }

    pub fn config(&self) -> &UpdateConfig {
        &self.config
    }

    pub fn compute(&self) -> Compute {
        self.compute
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

    /// Adam's learning rate from the next step on (the configured one until then).
    pub fn set_learning_rate(&mut self, rate: f64) {
        self.optimizer.set_learning_rate(rate);
    }

    /// The absolute TD error |Q(s, a) - target| of each row of the last step's batch.
    pub fn td_errors(&self) -> &[f32] {
        &self.td_errors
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
            target.follow(&self.online, tau);
        }
    }

    /// One gradient step on a batch, by the trainer's route.
    pub fn update(&mut self, batch: &CpuBatch) -> UpdateStats {
        match self.kernels.is_some() {
            true => self.update_on_kernels(batch),
            false => self.update_by_autograd(&batch.to_tensors(self.compute.device)),
        }
    }

    /// The kernels route: the same step as `update_by_autograd`, by `kernels`'s kernels on the
    /// networks' own buffers.
    fn update_on_kernels(&mut self, batch: &CpuBatch) -> UpdateStats {
        let kernels = self.kernels.as_mut().expect("the kernels route");
        // SAFETY: the online and target parameters and the gradient are three distinct buffers
        // this trainer owns; nothing else reads or writes them during the step.
        let (online, target, gradient) = unsafe {
            (
                cpu_slice(self.online.parameters()),
                self.target.as_ref().map(|t| &*cpu_slice(t.parameters())),
                cpu_slice(&self.gradient),
            )
        };
        let loss = match &mut self.split {
            None => kernels.loss_and_gradient(
                &self.config,
                online,
                target,
                batch,
                gradient,
                &mut self.td_errors,
            ),
            Some(split) => split.step(
                kernels,
                &self.config,
                (online, target),
                batch,
                gradient,
                &mut self.td_errors,
            ),
        };
        let grad_norm = clip_grad_norm_cpu(gradient, self.config.max_grad_norm);
        self.optimizer.step_cpu(online, gradient);
        UpdateStats { loss, grad_norm }
    }

    /// The autograd route: Huber loss between Q(s, a) and the targets, its gradient by
    /// libtorch's autograd, the clip, Adam.
    fn update_by_autograd(&mut self, batch: &Batch) -> UpdateStats {
        let targets = tch::no_grad(|| self.targets(batch));
        let parameters = self.online.parameters().set_requires_grad(true);
        let q = self.online.forward(&batch.observations);
        let predicted = q.gather(1, &batch.actions.unsqueeze(1), false).squeeze_dim(1);
        let beta = HUBER_BETA;
        let loss = predicted.smooth_l1_loss(&targets, Reduction::Mean, beta);
        self.td_errors = Vec::<f32>::try_from(
            tch::no_grad(|| (&predicted - &targets).abs()).to_device(Device::Cpu),
        )
        .expect("a float row per transition");
        loss.backward();
        let mut parameters = parameters.set_requires_grad(false);
        let mut gradient = parameters.grad();
        let grad_norm = clip_grad_norm(&mut gradient, self.config.max_grad_norm);
        self.optimizer.step(&mut parameters, &gradient);
        tch::no_grad(|| self.gradient.copy_(&gradient));
        parameters.zero_grad();
        UpdateStats { loss: loss.double_value(&[]), grad_norm: grad_norm.double_value(&[]) }
    }

    /// The TD target of each row: `r + discount * next value` (the next value clamped to the
    /// value bound, where there is one), less the advantage-learning term
    /// `alpha * (max_b Q'(s, b) - Q'(s, a))` over the valid actions of the row's state (the
    /// phase of the action taken), by the target network.
    fn targets(&self, batch: &Batch) -> Tensor {
        let next = match self.config.value_bound {
            Some(bound) => self.next_values(batch).clamp(-bound, bound),
            None => self.next_values(batch),
        };
        let targets = &batch.rewards + next * &batch.discounts;
        let alpha = self.config.advantage_learning;
        if alpha == 0.0 {
            return targets;
        }
        let target = self.target.as_ref().expect("validated: advantage learning has a target");
        let q = target.forward(&batch.observations);
        let masks = self.phase_masks.index_select(0, &batch.actions);
        let invalid = masks.logical_not();
        let best = match self.config.advantage_gap {
            AdvantageGap::Max => q.masked_fill(&invalid, f64::NEG_INFINITY).amax(1, false),
            AdvantageGap::Online => {
                let online = self.online.forward(&batch.observations);
                let chosen = online.masked_fill(&invalid, f64::NEG_INFINITY).argmax(1, true);
                q.gather(1, &chosen, false).squeeze_dim(1)
            }
        };
        let taken = q.gather(1, &batch.actions.unsqueeze(1), false).squeeze_dim(1);
        targets - (best - taken) * alpha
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
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::{Inputs, OutputInit};
    use tennis_sim::{Phase, OBSERVATION_SIZE};

    const AUTOGRAD: Compute =
        Compute { device: Device::Cpu, route: UpdateRoute::Autograd, kernel_threads: 1 };
    const KERNELS: Compute =
        Compute { device: Device::Cpu, route: UpdateRoute::Kernels, kernel_threads: 1 };

    /// A batch with every phase, terminal rows, and 1-, 2- and 3-step discounts (n-step returns
    /// differ from one-step ones only in the discount the replay buffer gives each row).
    fn batch(rows: usize) -> CpuBatch {
        let mut sampled = CpuBatch::with_capacity(rows);
        for row in 0..rows {
            let observation: Vec<f32> =
                (0..OBSERVATION_SIZE).map(|i| ((row * 7 + i * 3) % 5) as f32).collect();
            let next: Vec<f32> =
                (0..OBSERVATION_SIZE).map(|i| ((row * 5 + i) % 4) as f32).collect();
            let phase = Phase::ALL[row % 3];
            let action = phase.actions()[row % phase.actions().len()].id();
            let discount = if row % 9 == 0 { 0.0 } else { 0.99f32.powi(1 + (row % 3) as i32) };
            sampled.push(
                &observation,
                action,
                (row % 5) as f32 - 1.5,
                &next,
                &Phase::ALL[(row + 1) % 3].mask(),
                discount,
            );
        }
        sampled
    }

    #[test]
    fn the_autograd_loss_is_the_huber_loss_of_the_discounted_targets() {
        let mut trainer = Trainer::new(UpdateConfig::default(), 5, AUTOGRAD);
        let mut rows = batch(3);
        rows.discounts = vec![0.0, 0.99, 0.5];
        let tensors = rows.to_tensors(Device::Cpu);
        let next = tch::no_grad(|| trainer.next_values(&tensors));
        let targets: Vec<f64> = (0..3)
            .map(|i| {
                f64::from(rows.rewards[i])
                    + next.double_value(&[i as i64]) * f64::from(rows.discounts[i])
            })
            .collect();
        assert_eq!(targets[0], f64::from(rows.rewards[0]), "a done transition is not bootstrapped");
        assert!(next.double_value(&[1]) != 0.0 && next.double_value(&[2]) != 0.0);
        let q = tch::no_grad(|| trainer.online.forward(&tensors.observations));
        let loss: f64 = (0..3)
            .map(|i| {
                let d = (q.double_value(&[i as i64, rows.actions[i]]) - targets[i]).abs();
                if d < 1.0 {
                    0.5 * d * d
                } else {
                    d - 0.5
                }
            })
            .sum::<f64>()
            / 3.0;
        let before = trainer.online.to_flat_vec();
        let stats = trainer.update(&rows);
        assert!((stats.loss - loss).abs() < 1e-5, "{} vs {loss}", stats.loss);
        // Adam's first step moves every parameter with a non-zero gradient by about the learning
        // rate, against the sign of its gradient.
        let gradient = crate::cpu_floats(&trainer.gradient);
        let after = trainer.online.to_flat_vec();
        for ((b, a), g) in before.iter().zip(&after).zip(&gradient) {
            assert!((a - b) * g <= 0.0, "a parameter moved along its gradient");
            assert!((a - b).abs() <= 5e-4 * 1.0001);
        }
        assert_eq!(trainer.updates(), 1);
    }

    #[test]
    fn advantage_learning_lowers_each_target_by_the_gap_to_the_best_valid_action() {
        let config = UpdateConfig { advantage_learning: 0.5, ..UpdateConfig::default() };
        let trainer = Trainer::new(config, 8, AUTOGRAD);
        let plain = Trainer::new(UpdateConfig::default(), 8, AUTOGRAD);
        let rows = batch(12);
        let tensors = rows.to_tensors(Device::Cpu);
        let (with, without) = tch::no_grad(|| (trainer.targets(&tensors), plain.targets(&tensors)));
        let q = tch::no_grad(|| trainer.target.as_ref().unwrap().forward(&tensors.observations));
        for row in 0..12 {
            let action = Action::from_id(rows.actions[row] as usize).unwrap();
            let best = action
                .phase()
                .actions()
                .iter()
                .map(|a| q.double_value(&[row as i64, a.id() as i64]))
                .fold(f64::NEG_INFINITY, f64::max);
            let gap = best - q.double_value(&[row as i64, action.id() as i64]);
            assert!(gap >= 0.0);
            let lowered = without.double_value(&[row as i64]) - with.double_value(&[row as i64]);
            assert!((lowered - 0.5 * gap).abs() < 1e-5, "row {row}: {lowered} vs {}", 0.5 * gap);
        }
    }

    #[test]
    fn a_value_bound_clamps_the_next_value_and_nothing_else() {
        let tensors = batch(48).to_tensors(Device::Cpu);
        // The bound at the median next value of the same initial weights (the same seed).
        let free = Trainer::new(UpdateConfig::default(), 8, AUTOGRAD);
        let bound = tch::no_grad(|| free.next_values(&tensors)).abs().median().double_value(&[]);
        let bounded = UpdateConfig { value_bound: Some(bound), ..UpdateConfig::default() };
        let trainer = Trainer::new(bounded, 8, AUTOGRAD);
        let (with, next) =
            tch::no_grad(|| (trainer.targets(&tensors), trainer.next_values(&tensors)));
        let mut clamped = 0;
        for row in 0..48 {
            let at = |t: &Tensor| t.double_value(&[row]);
            let value = at(&next);
            clamped += usize::from(value.abs() > bound);
            let expected =
                at(&tensors.rewards) + value.clamp(-bound, bound) * at(&tensors.discounts);
            assert!((at(&with) - expected).abs() < 1e-6, "row {row}: {} vs {expected}", at(&with));
        }
        assert!((10..=38).contains(&clamped), "{clamped} of 48 next values beyond the bound");
    }

    #[test]
    fn the_online_gap_is_to_the_online_networks_choice_valued_by_the_target_network() {
        let config = UpdateConfig {
            advantage_learning: 0.5,
            advantage_gap: AdvantageGap::Online,
            ..UpdateConfig::default()
        };
        let mut trainer = Trainer::new(config, 8, AUTOGRAD);
        let rows = batch(48);
        // Steps apart from the target network, so that the two networks choose differently.
        for _ in 0..30 {
            trainer.update(&rows);
        }
        let tensors = rows.to_tensors(Device::Cpu);
        let (with, without, q, online) = tch::no_grad(|| {
            let without = &tensors.rewards + trainer.next_values(&tensors) * &tensors.discounts;
            let q = trainer.target.as_ref().unwrap().forward(&tensors.observations);
            (trainer.targets(&tensors), without, q, trainer.online.forward(&tensors.observations))
        });
        let (mut taken_by_online, mut not_targets_best) = (0, 0);
        for row in 0..48 {
            let value = |t: &Tensor, a: Action| t.double_value(&[row as i64, a.id() as i64]);
            let action = Action::from_id(rows.actions[row] as usize).unwrap();
            let valid = action.phase().actions();
            let chosen = *valid
                .iter()
                .max_by(|a, b| value(&online, **a).total_cmp(&value(&online, **b)))
                .unwrap();
            let best = valid.iter().map(|&a| value(&q, a)).fold(f64::NEG_INFINITY, f64::max);
            not_targets_best += usize::from(best - value(&q, chosen) > 1e-6);
            taken_by_online += usize::from(chosen == action);
            let gap = value(&q, chosen) - value(&q, action);
            let lowered = without.double_value(&[row as i64]) - with.double_value(&[row as i64]);
            assert!((lowered - 0.5 * gap).abs() < 1e-5, "row {row}: {lowered} vs {}", 0.5 * gap);
        }
        // Both cases the max gap would treat otherwise occur in the batch.
        assert!(
            taken_by_online > 0 && not_targets_best > 0,
            "{taken_by_online} rows took the online choice; {not_targets_best} where it is not \
             the target network's best"
        );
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
                    AUTOGRAD,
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

    /// The kernels route against the autograd reference, step by step for 40 steps with the targets
    /// moving and the target network synchronised now and then: the loss, the gradient norm, the
    /// clipped gradient element by element, Adam's moments and the parameters; on one thread, and
    /// with the batch split over five (shares of 19 and 20 rows).
    /// The largest difference between two trainers' last TD errors, row by row.
    fn td_error_gap(a: &Trainer, b: &Trainer) -> f32 {
        a.td_errors().iter().zip(b.td_errors()).map(|(x, y)| (x - y).abs()).fold(0.0, f32::max)
    }

    #[test]
    fn the_kernels_route_skips_no_bootstrap_it_needs() {
        // Batches in which every row, or none, ends its horizon (the kernels route evaluates only
        // the next states of the rows that bootstrap), with and without advantage learning.
        for advantage_learning in [0.0, 0.9] {
            let config = UpdateConfig { advantage_learning, ..UpdateConfig::default() };
            for discount in [0.0, 0.99] {
                let mut batch = batch(40);
                batch.discounts.iter_mut().for_each(|d| *d = discount);
                let mut kernels = Trainer::new(config, 4, KERNELS);
                let mut reference = Trainer::new(config, 4, AUTOGRAD);
                let (a, b) = (kernels.update(&batch), reference.update(&batch));
                let gap = td_error_gap(&kernels, &reference);
                assert!(gap < 1e-5, "discount {discount}, alpha {advantage_learning}: {gap}");
                assert!((a.loss - b.loss).abs() < 1e-6 * b.loss.max(1.0));
            }
        }
    }

    #[test]
    fn the_kernels_route_follows_the_autograd_reference() {
        let cases = [
            (Algorithm::DuelingDouble, 0.0, AdvantageGap::Max, Inputs::Raw, NextActions::Valid),
            (
                Algorithm::DuelingDouble,
                0.9,
                AdvantageGap::Online,
                Inputs::Point,
                NextActions::Valid,
            ),
            (Algorithm::DuelingDouble, 0.9, AdvantageGap::Max, Inputs::Raw, NextActions::Valid),
            (Algorithm::DuelingDouble, 0.9, AdvantageGap::Max, Inputs::Scaled, NextActions::Valid),
            (Algorithm::DuelingDouble, 0.9, AdvantageGap::Max, Inputs::Point, NextActions::Valid),
            (Algorithm::DuelingDouble, 0.0, AdvantageGap::Max, Inputs::Raw, NextActions::All),
            (Algorithm::Double, 0.0, AdvantageGap::Max, Inputs::Raw, NextActions::All),
            (Algorithm::Double, 0.3, AdvantageGap::Max, Inputs::Raw, NextActions::Valid),
            (Algorithm::Dueling, 0.5, AdvantageGap::Max, Inputs::Raw, NextActions::Valid),
            (Algorithm::Dqn, 0.0, AdvantageGap::Max, Inputs::Raw, NextActions::Valid),
            (
                Algorithm::DuelingDouble,
                0.9,
                AdvantageGap::Max,
                Inputs::PointPhase,
                NextActions::Valid,
            ),
        ];
        // Every case at the paper's width, the strategy preset's (point inputs, advantage
        // learning 0.9) also at 64 hidden units and with its next values clamped to +-0.05.
        let paper = crate::network::PAPER_HIDDEN_UNITS;
        let widths = cases
            .into_iter()
            .map(|case| (case, paper, None))
            .chain([(cases[4], 64, None), (cases[4], paper, Some(0.05))]);
        for (
            (
                (algorithm, advantage_learning, advantage_gap, inputs, next_actions),
                hidden_units,
                value_bound,
            ),
            threads,
        ) in widths.flat_map(|case| [(case, 1), (case, 5)])
        {
            let config = UpdateConfig {
                algorithm,
                advantage_learning,
                advantage_gap,
                inputs,
                next_actions,
                hidden_units,
                value_bound,
                ..UpdateConfig::default()
            };
            let case = format!("{config:?} on {threads} threads");
            let mut kernels =
                Trainer::new(config, 4, Compute { kernel_threads: threads, ..KERNELS });
            let mut reference = Trainer::new(config, 4, AUTOGRAD);
            for step in 0..40 {
                let mut batch = batch(96);
                // Rewards change with the step so that the targets move.
                for r in &mut batch.rewards {
                    *r += (step % 7) as f32 * 0.3;
                }
                let a = kernels.update(&batch);
                let b = reference.update(&batch);
                let td_gap = td_error_gap(&kernels, &reference);
                assert_eq!(kernels.td_errors().len(), 96, "{case}");
                assert!(td_gap < 1e-4, "{case} step {step}: TD errors differ by {td_gap}");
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
                if step < 3 {
                    // The same clipped gradient, element by element, while the parameters are
                    // still within rounding of each other.
                    let scale = reference.gradient.abs().max().double_value(&[]);
                    let gap = max_difference(&kernels.gradient, &reference.gradient);
                    assert!(
                        gap < 1e-5 * scale,
                        "{case}: gradients differ by {gap} (scale {scale})"
                    );
                }
                if step % 10 == 9 {
                    kernels.sync_target();
                    reference.sync_target();
                }
            }
            // 40 Adam steps of at most 5e-4 each: the parameters agree far inside one step.
            let gap = max_difference(kernels.online.parameters(), reference.online.parameters());
            assert!(gap < 5e-5, "{case}: parameters differ by {gap} after 40 steps");
            assert_eq!((kernels.updates(), reference.updates()), (40, 40));
            let (m, v, _) = kernels.optimizer.state();
            let (m_ref, v_ref, _) = reference.optimizer.state();
            assert!(max_difference(m, m_ref) < 1e-6 && max_difference(v, v_ref) < 1e-7, "{case}");
        }
    }

    /// Zero output layers start every Q-value at 0 (the target network too); the first step
    /// moves them, so the network learns from there. Scaled ones start every Q-value at the
    /// factor times the uniform draw's (the output is linear in the output layers), and the
    /// factor is parsed in (0, 1) only.
    #[test]
    fn output_layers_start_at_zero_or_scaled_and_learn() {
        for algorithm in [Algorithm::DuelingDouble, Algorithm::Double] {
            let rows = batch(32);
            let observations = rows.observations.clone();
            let trainer = |output_init| {
                Trainer::new(
                    UpdateConfig { algorithm, output_init, ..Default::default() },
                    3,
                    KERNELS,
                )
            };
            let values = |trainer: &Trainer| trainer.online().q_values(&observations);
            let uniform = values(&trainer(OutputInit::Uniform));
            assert!(uniform.iter().any(|&q| q != 0.0), "{algorithm:?}: the default is not zero");
            let mut zero = trainer(OutputInit::Zero);
            assert!(values(&zero).iter().all(|&q| q == 0.0), "{algorithm:?}");
            let target = zero.target().unwrap().q_values(&observations);
            assert!(target.iter().all(|&q| q == 0.0), "{algorithm:?}");
            zero.update(&rows);
            assert!(values(&zero).iter().any(|&q| q != 0.0), "{algorithm:?}: one step moves them");
            let scaled = values(&trainer(OutputInit::Scaled(0.1)));
            for (s, u) in scaled.iter().zip(&uniform) {
                assert!((s - 0.1 * u).abs() < 1e-6, "{algorithm:?}: {s} against 0.1 x {u}");
            }
        }
        assert_eq!("scaled:0.1".parse::<OutputInit>(), Ok(OutputInit::Scaled(0.1)));
        for bad in ["scaled:0", "scaled:1", "scaled:-0.5", "scaled:x", "scaled", "small"] {
            assert!(
                bad.parse::<OutputInit>().unwrap_err().contains("unknown output init"),
                "{bad}"
            );
        }
    }

    #[test]
    fn devices_and_routes_are_checked() {
        assert_eq!(Compute::parse("cpu", None).unwrap(), KERNELS);
        assert_eq!(Compute::parse("cpu", Some(UpdateRoute::Autograd)).unwrap(), AUTOGRAD);
        assert!(Compute::parse("tpu", None).unwrap_err().contains("unknown device"));
        assert!(Compute::parse("cuda:x", None).is_err());
        if tch::Cuda::device_count() == 0 {
            assert!(Compute::parse("cuda", None).unwrap_err().contains("no CUDA device 0"));
        }
        assert!("hand".parse::<UpdateRoute>().is_err());
    }
}
