//! Actor throughput on one core: steps per second of the lockstep (V matches side by side, one
//! batched forward pass per step, transitions appended to a batch) at several widths V, with the
//! strategy preset's network (the point's state, 64 hidden units), at its epsilon (0.5) and
//! greedy (0), beside the same loop with every action random
//! (no forward pass: the simulator's own rate); then the forward pass alone at each width, by the
//! CPU kernels (`tennis_dqn::q_values` on the CPU) against libtorch (`QNetwork::q_values`), as a
//! ratio measured in the same run. Run with `cargo bench -p tennis-actor` (`-- <seconds>` per
//! measurement, default 2).

use std::time::{Duration, Instant};
use tch::Device;
use tennis_actor::Lockstep;
use tennis_dqn::{q_values, Architecture, QNetwork, Shape};
use tennis_protocol::{PlaySchedule, TransitionBatch};
use tennis_sim::{MatchConfig, OBSERVATION_SIZE};

const WIDTHS: [usize; 4] = [1, 16, 64, 256];

/// Steps per second of a lockstep of `width` at `epsilon` for about `budget`.
fn lockstep_rate(network: &QNetwork, width: usize, epsilon: f64, budget: Duration) -> f64 {
    let schedule = PlaySchedule {
        match_config: MatchConfig::training(0.9),
        epsilon,
        phase_shares: Default::default(),
        sparring: None,
        start_fatigue: Default::default(),
    };
    let mut lockstep = Lockstep::new(0, schedule, width, 1, 0).expect("a valid width");
    let mut batch = TransitionBatch::new("bench", "bench", 0, 0, 8192);
    let mut finished = Vec::new();
    let started = Instant::now();
    while started.elapsed() < budget {
        for _ in 0..64 {
            lockstep.step(network, &mut batch, &mut finished).expect("valid play");
        }
        batch.clear();
        finished.clear();
    }
    lockstep.steps() as f64 / started.elapsed().as_secs_f64()
}

/// Microseconds per forward pass over `width` rows: (CPU kernels, libtorch).
fn forward_micros(network: &QNetwork, width: usize, budget: Duration) -> (f64, f64) {
    let rows: Vec<f32> = (0..width * OBSERVATION_SIZE).map(|i| (i % 7) as f32 * 0.3).collect();
    let time = |pass: &mut dyn FnMut()| {
        let (started, mut calls) = (Instant::now(), 0u64);
        while started.elapsed() < budget {
            pass();
            calls += 1;
        }
        started.elapsed().as_secs_f64() * 1e6 / calls as f64
    };
    let kernels = time(&mut || {
        std::hint::black_box(q_values(network, &rows));
    });
    let libtorch = time(&mut || {
        std::hint::black_box(network.q_values(&rows));
    });
    (kernels, libtorch)
}

fn main() {
    let seconds = std::env::args().skip(1).find_map(|a| a.parse::<f64>().ok()).unwrap_or(2.0);
    let budget = Duration::from_secs_f64(seconds);
    tch::set_num_threads(1);
    let strategy = Shape { architecture: Architecture::PointDueling, hidden_units: 64 };
    let network = QNetwork::new(strategy, 7, Device::Cpu);
    println!("| lockstep width | random actions (no network) | epsilon 0.5 | greedy |");
    println!("|---|---|---|---|");
    for width in WIDTHS {
        let rates = [1.0, 0.5, 0.0].map(|epsilon| lockstep_rate(&network, width, epsilon, budget));
        println!("| {width} | {:.0} | {:.0} | {:.0} |", rates[0], rates[1], rates[2]);
    }
    println!("\n| rows | CPU kernels us | libtorch us | libtorch / kernels |");
    println!("|---|---|---|---|");
    for width in WIDTHS {
        let (kernels, libtorch) = forward_micros(&network, width, budget);
        println!("| {width} | {kernels:.1} | {libtorch:.1} | {:.2} |", libtorch / kernels);
    }
}
