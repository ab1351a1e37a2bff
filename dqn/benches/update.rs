//! Learner and actor costs on one thread. The update of the paper's Dueling Double DQN at batch
//! 128 and 512 beside a plain tch autograd port of the same update (the obvious one: `nn::linear`
//! layers, autograd's backward, `nn::Adam` with its gradient-norm clip), measured in the same run,
//! with their ratio; the other algorithms; the tensor route the update takes on a GPU; inference
//! per state at batch 1 and 64. Run with `cargo bench -p tennis-dqn` (after `source
//! launch/env.sh`), on an otherwise idle machine.

use std::hint::black_box;
use std::time::Instant;
use tch::nn::{self, Module, OptimizerConfig};
use tch::{Device, Kind, Reduction, Tensor};
use tennis_dqn::{Algorithm, HostBatch, QNetwork, Trainer, UpdateConfig};
use tennis_sim::{Phase, ACTION_COUNT, OBSERVATION_SIZE};

fn random_batch(rows: usize, seed: usize) -> HostBatch {
    let mut batch = HostBatch::with_capacity(rows);
    let value = |i: usize| ((i * 2_654_435_761 + seed) % 1000) as f32 / 250.0;
    for row in 0..rows {
        let observation: Vec<f32> = (0..OBSERVATION_SIZE).map(|i| value(row * 31 + i)).collect();
        let next: Vec<f32> = (0..OBSERVATION_SIZE).map(|i| value(row * 37 + i + 5)).collect();
        let phase = Phase::ALL[row % 3];
        let action = phase.actions()[row % phase.actions().len()].id();
        batch.push(
            &observation,
            action,
            value(row) - 1.0,
            &next,
            &Phase::ALL[(row + 1) % 3].mask(),
            if row % 50 == 0 { 0.0 } else { 0.99 },
        );
    }
    batch
}

/// Median of `rounds` timings of `iterations` calls, in microseconds per call.
fn time_per_call(rounds: usize, iterations: usize, mut f: impl FnMut()) -> f64 {
    let mut timings: Vec<f64> = (0..rounds)
        .map(|_| {
            let started = Instant::now();
            for _ in 0..iterations {
                f();
            }
            started.elapsed().as_secs_f64() * 1e6 / iterations as f64
        })
        .collect();
    timings.sort_by(f64::total_cmp);
    timings[rounds / 2]
}

/// The paper's dueling network as the obvious tch port writes it.
struct AutogradDueling {
    layers: [nn::Linear; 6],
}

impl AutogradDueling {
    fn new(path: &nn::Path) -> AutogradDueling {
        let c = Default::default();
        AutogradDueling {
            layers: [
                nn::linear(path / "fc1", OBSERVATION_SIZE as i64, 128, c),
                nn::linear(path / "fc2", 128, 128, c),
                nn::linear(path / "value_fc", 128, 64, c),
                nn::linear(path / "adv_fc", 128, 64, c),
                nn::linear(path / "value_out", 64, 1, c),
                nn::linear(path / "adv_out", 64, ACTION_COUNT as i64, c),
            ],
        }
    }

    fn forward(&self, x: &Tensor) -> Tensor {
        let [fc1, fc2, value_fc, adv_fc, value_out, adv_out] = &self.layers;
        let h = fc2.forward(&fc1.forward(x).relu()).relu();
        let value = value_out.forward(&value_fc.forward(&h).relu());
        let advantage = adv_out.forward(&adv_fc.forward(&h).relu());
        &value + &advantage - advantage.mean_dim(1, true, Kind::Float)
    }
}

/// The baseline: the update written with autograd, from the same host batch.
struct AutogradUpdate {
    online: AutogradDueling,
    target: AutogradDueling,
    optimizer: nn::Optimizer,
}

impl AutogradUpdate {
    fn new() -> AutogradUpdate {
        let online_store = nn::VarStore::new(Device::Cpu);
        let mut target_store = nn::VarStore::new(Device::Cpu);
        let online = AutogradDueling::new(&online_store.root());
        let target = AutogradDueling::new(&target_store.root());
        target_store.copy(&online_store).expect("the same variables");
        let optimizer = nn::Adam::default().build(&online_store, 5e-4).expect("an optimiser");
        AutogradUpdate { online, target, optimizer }
    }

    fn update(&mut self, host: &HostBatch) -> f64 {
        let batch = host.to_tensors(Device::Cpu);
        let targets = tch::no_grad(|| {
            let next_q = self.online.forward(&batch.next_observations);
            let chosen = next_q
                .masked_fill(&batch.next_masks.logical_not(), f64::NEG_INFINITY)
                .argmax(1, true);
            let next_values = self
                .target
                .forward(&batch.next_observations)
                .gather(1, &chosen, false)
                .squeeze_dim(1);
            &batch.rewards + next_values * &batch.discounts
        });
        let predicted = self
            .online
            .forward(&batch.observations)
            .gather(1, &batch.actions.unsqueeze(1), false)
            .squeeze_dim(1);
        let loss = predicted.smooth_l1_loss(&targets, Reduction::Mean, 1.0);
        self.optimizer.zero_grad();
        loss.backward();
        self.optimizer.clip_grad_norm(1.0);
        self.optimizer.step();
        loss.double_value(&[])
    }
}

fn main() {
    tch::set_num_threads(1);
    let device = Device::Cpu;
    for rows in [128usize, 512] {
        let host = random_batch(rows, 1);
        let iterations = 150_000 / rows;
        let mut trainer = Trainer::new(UpdateConfig::default(), 0, device);
        let mut baseline = AutogradUpdate::new();
        let project = time_per_call(7, iterations, || {
            black_box(trainer.update_host(&host));
        });
        let autograd = time_per_call(7, iterations, || {
            black_box(baseline.update(&host));
        });
        println!(
            "update dueling-double batch {rows}: {project:.1} us; autograd baseline {autograd:.1} us; ratio {:.2} ({:.0} and {:.0} samples per second)",
            autograd / project,
            rows as f64 * 1e6 / project,
            rows as f64 * 1e6 / autograd,
        );
    }
    let host = random_batch(128, 1);
    for algorithm in [Algorithm::Double, Algorithm::Dueling, Algorithm::Dqn] {
        let mut trainer =
            Trainer::new(UpdateConfig { algorithm, ..UpdateConfig::default() }, 0, device);
        let micros = time_per_call(7, 1000, || {
            black_box(trainer.update_host(&host));
        });
        println!("update {:<15} batch 128: {micros:>7.1} us", algorithm.name());
    }
    let advantage = UpdateConfig { advantage_learning: 0.9, ..UpdateConfig::default() };
    let mut trainer = Trainer::new(advantage, 0, device);
    let micros = time_per_call(7, 1000, || {
        black_box(trainer.update_host(&host));
    });
    println!("update dueling-double with advantage learning batch 128: {micros:>7.1} us");
    let mut trainer = Trainer::new(UpdateConfig::default(), 0, device);
    let micros = time_per_call(7, 500, || {
        black_box(trainer.update(&host.to_tensors(device)));
    });
    println!(
        "update dueling-double batch 128 by tensor operations (the GPU route): {micros:>7.1} us"
    );
    let net = QNetwork::new(tennis_dqn::Architecture::Dueling, 0, device);
    for rows in [1usize, 64] {
        let observations: Vec<f32> = (0..rows * OBSERVATION_SIZE).map(|i| (i % 7) as f32).collect();
        let micros = time_per_call(7, 2000, || {
            black_box(net.q_values(&observations));
        });
        println!(
            "inference dueling batch {rows:>3}: {micros:>7.1} us per call, {:>6.2} us per state ({} Q-values each)",
            micros / rows as f64,
            ACTION_COUNT
        );
    }
}
