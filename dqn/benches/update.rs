//! Learner and actor costs on one thread. The update of the paper's Dueling Double DQN at batch
//! 128 and 512 by the kernels route beside the autograd route (the same step by libtorch's autograd,
//! the route a GPU takes), measured in the same run, with their ratio; the other algorithms;
//! inference per state at batch 1 and 64; the kernels route's batch of 512 split over two threads
//! against one; the strategy preset's update at 128 hidden units against its 64, on two threads
//! against one, and with a fifth of its rows ending their point against none, interleaved. Run
//! with `cargo bench -p tennis-dqn` (after `source launch/env.sh`), on an otherwise idle machine.

use std::hint::black_box;
use std::time::Instant;
use tch::Device;
use tennis_dqn::{
    Algorithm, Compute, CpuBatch, Inputs, QNetwork, Trainer, UpdateConfig, UpdateRoute,
};
use tennis_sim::{Phase, ACTION_COUNT, OBSERVATION_SIZE};

fn random_batch(rows: usize, seed: usize) -> CpuBatch {
    let mut batch = CpuBatch::with_capacity(rows);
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

/// Two workloads timed in turn, five rounds each of three medians of 200 calls: the median round
/// of each, in microseconds per call.
fn interleaved<A, B>(mut a: impl FnMut() -> A, mut b: impl FnMut() -> B) -> (f64, f64) {
    let (mut on_a, mut on_b) = (Vec::new(), Vec::new());
    for _ in 0..5 {
        on_a.push(time_per_call(3, 200, || {
            black_box(a());
        }));
        on_b.push(time_per_call(3, 200, || {
            black_box(b());
        }));
    }
    on_a.sort_by(f64::total_cmp);
    on_b.sort_by(f64::total_cmp);
    (on_a[2], on_b[2])
}

fn main() {
    tch::set_num_threads(1);
    let device = Device::Cpu;
    let kernels_route = Compute::default();
    let autograd_route = Compute { device, route: UpdateRoute::Autograd, kernel_threads: 1 };
    for rows in [128usize, 512] {
        let sampled = random_batch(rows, 1);
        let iterations = 150_000 / rows;
        let mut trainer = Trainer::new(UpdateConfig::default(), 0, kernels_route);
        let mut baseline = Trainer::new(UpdateConfig::default(), 0, autograd_route);
        let project = time_per_call(7, iterations, || {
            black_box(trainer.update(&sampled));
        });
        let autograd = time_per_call(7, iterations, || {
            black_box(baseline.update(&sampled));
        });
        println!(
            "update dueling-double batch {rows}: kernels route {project:.1} us; autograd route {autograd:.1} us; ratio {:.2} ({:.0} and {:.0} samples per second)",
            autograd / project,
            rows as f64 * 1e6 / project,
            rows as f64 * 1e6 / autograd,
        );
    }
    // The kernels route with each batch split over two threads (`--threads 2`), against one, at the
    // strategy preset's batch of 512 and advantage learning.
    let sampled = random_batch(512, 1);
    let preset = UpdateConfig { advantage_learning: 0.9, ..UpdateConfig::default() };
    let mut one = Trainer::new(preset, 0, kernels_route);
    let mut two = Trainer::new(preset, 0, Compute { kernel_threads: 2, ..kernels_route });
    let (one_us, two_us) = interleaved(|| one.update(&sampled), || two.update(&sampled));
    println!(
        "update dueling-double with advantage learning batch 512: one thread {one_us:.1} us; two threads {two_us:.1} us; ratio {:.2}",
        one_us / two_us
    );
    // The strategy preset's update (the point's state, advantage learning, batch 512) at the
    // paper's width against the preset's 64 hidden units.
    let strategy = UpdateConfig { inputs: Inputs::Point, ..preset };
    let mut wide = Trainer::new(strategy, 0, kernels_route);
    let mut narrow = Trainer::new(UpdateConfig { hidden_units: 64, ..strategy }, 0, kernels_route);
    let (wide_us, narrow_us) = interleaved(|| wide.update(&sampled), || narrow.update(&sampled));
    println!(
        "update of the strategy preset batch 512: 128 hidden units {wide_us:.1} us; 64 hidden units {narrow_us:.1} us; ratio {:.2}",
        wide_us / narrow_us
    );
    // The preset's update over both cores (`--threads 2`, what local.sh gives it), against one.
    let mut split = Trainer::new(
        UpdateConfig { hidden_units: 64, ..strategy },
        0,
        Compute { kernel_threads: 2, ..kernels_route },
    );
    let (split_us, narrow_us) = interleaved(|| split.update(&sampled), || narrow.update(&sampled));
    println!(
        "update of the strategy preset batch 512: two threads {split_us:.1} us; one thread {narrow_us:.1} us; ratio {:.2}",
        narrow_us / split_us
    );
    // The rows that end their point (a fifth of the strategy preset's buffer: 21% measured in
    // its run) skip their next states' forward passes; against a batch where every row
    // bootstraps.
    let mut ending = sampled.clone();
    for (row, discount) in ending.discounts.iter_mut().enumerate() {
        *discount = if row % 5 == 0 { 0.0 } else { 1.0 };
    }
    let mut bootstrapping = sampled.clone();
    bootstrapping.discounts.iter_mut().for_each(|d| *d = 1.0);
    let mut twin = Trainer::new(UpdateConfig { hidden_units: 64, ..strategy }, 0, kernels_route);
    let (ending_us, bootstrapping_us) =
        interleaved(|| narrow.update(&ending), || twin.update(&bootstrapping));
    println!(
        "update of the strategy preset batch 512: a fifth of the rows ending their point {ending_us:.1} us; none {bootstrapping_us:.1} us; ratio {:.2}",
        bootstrapping_us / ending_us
    );
    // Narrower networks (32 and 48 hidden units) against 64.
    for units in [32, 48] {
        let mut member =
            Trainer::new(UpdateConfig { hidden_units: units, ..strategy }, 0, kernels_route);
        let (member_us, narrow_us) =
            interleaved(|| member.update(&sampled), || narrow.update(&sampled));
        println!(
            "update of the strategy preset batch 512: {units} hidden units {member_us:.1} us; 64 hidden units {narrow_us:.1} us; ratio {:.2}",
            member_us / narrow_us
        );
    }
    let sampled = random_batch(128, 1);
    for algorithm in [Algorithm::Double, Algorithm::Dueling, Algorithm::Dqn] {
        let mut trainer =
            Trainer::new(UpdateConfig { algorithm, ..UpdateConfig::default() }, 0, kernels_route);
        let micros = time_per_call(7, 1000, || {
            black_box(trainer.update(&sampled));
        });
        println!("update {:<15} batch 128: {micros:>7.1} us", algorithm.name());
    }
    let advantage = UpdateConfig { advantage_learning: 0.9, ..UpdateConfig::default() };
    let mut trainer = Trainer::new(advantage, 0, kernels_route);
    let micros = time_per_call(7, 1000, || {
        black_box(trainer.update(&sampled));
    });
    println!("update dueling-double with advantage learning batch 128: {micros:>7.1} us");
    let net = QNetwork::new(tennis_dqn::Shape::paper(tennis_dqn::Architecture::Dueling), 0, device);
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
