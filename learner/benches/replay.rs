//! Replay sampling and the learner's update rate against the buffer's size: batches of 512 (the
//! strategy preset's) drawn from full buffers of 0.5 M, 5 M and 20 M transitions into a reused
//! CPU batch, alone and followed by the preset's gradient step (updates per second, sampling
//! included), with each buffer's memory and the ratio to 0.5 M measured in the same run; beside
//! the paper's 128 from 20,000 and the conversion into tensors. Run with `cargo bench -p tennis-learner --bench replay` (20 M transitions take about 3.3 GB).

use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use std::time::Instant;
use tennis_dqn::{CpuBatch, Trainer};
use tennis_learner::{Horizon, Preset, ReplayBuffer};
use tennis_protocol::TransitionBatch;

fn full_buffer(capacity: usize) -> ReplayBuffer {
    let mut buffer = ReplayBuffer::new(capacity, Horizon::Point, 1.0);
    let source = TransitionBatch::first_serves("bench", "bench", 4096);
    while buffer.len() < capacity {
        for i in 0..source.len() {
            buffer.push(&source, i);
        }
    }
    buffer
}

/// Microseconds per call of `step`, over `rounds` calls.
fn micros(rounds: usize, mut step: impl FnMut()) -> f64 {
    step(); // touch the code and the buffers once
    let started = Instant::now();
    for _ in 0..rounds {
        step();
    }
    started.elapsed().as_secs_f64() * 1e6 / rounds as f64
}

fn main() {
    tch::set_num_threads(1);
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(1);
    let paper = full_buffer(20_000);
    let mut batch = CpuBatch::with_capacity(128);
    let sample = micros(20_000, || paper.sample_into(128, &mut rng, &mut batch));
    let tensors = micros(20_000, || {
        std::hint::black_box(batch.to_tensors(tch::Device::Cpu));
    });
    println!("replay sample 128 of 20000: {sample:.1} us; to tensors: {tensors:.1} us\n");
    println!("| transitions held | memory GB | sample 512 us | sample + update us | updates/s | updates/s against 0.5 M |");
    println!("|---|---|---|---|---|---|");
    let config = Preset::Strategy.config();
    let mut trainer = Trainer::new(config.update, 1, Default::default());
    let mut batch = CpuBatch::with_capacity(512);
    let mut baseline = None;
    for capacity in [500_000, 5_000_000, 20_000_000] {
        let buffer = full_buffer(capacity);
        let sample = micros(5_000, || buffer.sample_into(512, &mut rng, &mut batch));
        let step = micros(2_000, || {
            buffer.sample_into(512, &mut rng, &mut batch);
            trainer.update(&batch);
        });
        let rate = 1e6 / step;
        let against = rate / *baseline.get_or_insert(rate);
        println!(
            "| {capacity} | {:.2} | {sample:.1} | {step:.0} | {rate:.0} | {against:.3} |",
            buffer.memory_bytes() as f64 / 1e9
        );
    }
}
