//! What the wire form costs a transition (run with `cargo bench -p tennis-protocol --bench codec
//! --features fixtures`): a batch of 256 real transitions encoded, then received (checksum, decoding and
//! validation), against the CRC-32 of the same bytes alone, timed in the same run, rounds
//! alternating so that a noisy machine slows both alike.

use std::hint::black_box;
use std::time::Instant;
use tennis_protocol::*;

const RUN: &str = "codec-bench";
const BATCH: usize = 256;
const ROUNDS: usize = 20;
const PER_ROUND: usize = 200;

fn seconds(mut work: impl FnMut()) -> f64 {
    let start = Instant::now();
    for _ in 0..PER_ROUND {
        work();
    }
    start.elapsed().as_secs_f64() / PER_ROUND as f64
}

fn median(mut values: Vec<f64>) -> f64 {
    values.sort_by(f64::total_cmp);
    values[values.len() / 2]
}

fn main() {
    let message = Message::Transitions(TransitionBatch::first_serves(RUN, "bench", BATCH));
    let bytes = encode(&message);
    let (mut encoding, mut receiving, mut checksum) = (vec![], vec![], vec![]);
    for _ in 0..ROUNDS {
        encoding.push(seconds(|| drop(black_box(encode(black_box(&message))))));
        receiving.push(seconds(|| drop(black_box(receive(black_box(&bytes), RUN).unwrap()))));
        checksum.push(seconds(|| {
            black_box(crc32fast::hash(black_box(&bytes[4..])));
        }));
    }
    let per_transition = |s: f64| s / BATCH as f64 * 1e9;
    let (encoding, receiving, checksum) = (median(encoding), median(receiving), median(checksum));
    println!("a batch of {BATCH} transitions, {} bytes; medians of {ROUNDS} rounds:", bytes.len());
    println!("  encode (checksum included)   {:8.1} ns a transition", per_transition(encoding));
    println!("  receive (checksum included)  {:8.1} ns a transition", per_transition(receiving));
    println!("  the checksum alone           {:8.1} ns a transition", per_transition(checksum));
    println!(
        "  the checksum's share: {:.1}% of encoding, {:.1}% of receiving (it runs once in each)",
        100.0 * checksum / encoding,
        100.0 * checksum / receiving
    );
}
