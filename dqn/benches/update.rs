//! Learner and actor costs on one thread: one update at batch 128 for each algorithm, and
//! inference per state at batch 1 and 64. Run with `cargo bench -p tennis-dqn` (after
//! `source launch/env.sh`).

use std::hint::black_box;
use std::time::Instant;
use tch::Device;
use tennis_dqn::{Algorithm, HostBatch, QNetwork, Trainer, UpdateConfig};
use tennis_sim::{Phase, ACTION_COUNT, OBSERVATION_SIZE};

const BATCH: usize = 128;

fn random_batch(seed: usize) -> HostBatch {
    let mut batch = HostBatch::with_capacity(BATCH);
    let value = |i: usize| ((i * 2_654_435_761 + seed) % 1000) as f32 / 250.0;
    for row in 0..BATCH {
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

fn main() {
    tch::set_num_threads(1);
    let device = Device::Cpu;
    let host = random_batch(1);
    for algorithm in
        [Algorithm::DuelingDouble, Algorithm::Double, Algorithm::Dueling, Algorithm::Dqn]
    {
        let mut trainer =
            Trainer::new(UpdateConfig { algorithm, ..UpdateConfig::default() }, 0, device);
        let micros = time_per_call(7, 300, || {
            let batch = host.to_tensors(device);
            black_box(trainer.update(&batch));
        });
        println!(
            "update {:<15} batch {BATCH}: {micros:>7.1} us (batch assembly included)",
            algorithm.name()
        );
    }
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
