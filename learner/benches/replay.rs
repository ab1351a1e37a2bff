//! Replay sampling cost: one batch of 128 from a full 20,000-transition buffer, into a reused
//! host batch and then into tensors. Run with `cargo bench -p tennis-learner`.

use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use std::time::Instant;
use tennis_dqn::HostBatch;
use tennis_learner::{Horizon, ReplayBuffer};
use tennis_protocol::TransitionBatch;

fn main() {
    let mut buffer = ReplayBuffer::new(20_000, Horizon::Match, 0.99);
    let batch = TransitionBatch::first_serves("bench", "bench", 20_000);
    for i in 0..batch.len() {
        buffer.push(&batch, i);
    }
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(1);
    let mut batch = HostBatch::with_capacity(128);
    let rounds = 20_000;
    let started = Instant::now();
    for _ in 0..rounds {
        buffer.sample_into(128, &mut rng, &mut batch);
    }
    let sample = started.elapsed().as_secs_f64() * 1e6 / rounds as f64;
    let started = Instant::now();
    for _ in 0..rounds {
        std::hint::black_box(batch.to_tensors(tch::Device::Cpu));
    }
    let tensors = started.elapsed().as_secs_f64() * 1e6 / rounds as f64;
    println!("replay sample 128 of 20000: {sample:.1} us; to tensors: {tensors:.1} us");
}
