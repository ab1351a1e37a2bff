//! Transport on loopback between real Zenoh sessions (run with `cargo bench -p tennis-transport`):
//! 1. transitions per second one subscriber receives, decodes and validates, from one publisher
//!    sending batches of 256 with blocking congestion control;
//! 2. the delay from publishing a dueling network's weight snapshot to its arrival at each of 4
//!    subscriber sessions (median and 99th percentile over 200 snapshots).
//!
//! Everything runs on 127.0.0.1 and stops by itself.

use std::net::TcpListener;
use std::time::{Duration, Instant};
use tennis_protocol::*;
use tennis_sim::MatchConfig;
use tennis_transport::{open_session, ZenohArgs};
use zenoh::qos::CongestionControl;

const RUN: &str = "bench";
const BATCH: usize = 256;
const BATCHES: usize = 4000;
const SNAPSHOTS: usize = 200;
const SUBSCRIBERS: usize = 4;
const DUELING_PARAMETERS: usize = 36_171;

fn free_endpoint() -> String {
    let port = TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port();
    format!("tcp/127.0.0.1:{port}")
}

fn snapshot(version: u64) -> Vec<u8> {
    let tensor = NamedTensor {
        name: "all".into(),
        shape: vec![DUELING_PARAMETERS as u32],
        values: FloatBlock(vec![0.01; DUELING_PARAMETERS]),
    };
    encode(&Message::Weights(WeightSnapshot {
        header: Header::new(RUN),
        version,
        matches: 0,
        schedule: PlaySchedule {
            match_config: MatchConfig::training(0.4),
            epsilon: 1.0,
            phase_shares: Default::default(),
            sparring: None,
            start_fatigue: Default::default(),
        },
        training_over: false,
        architecture: "dueling".into(),
        tensors: vec![tensor],
    }))
}

async fn ingest() {
    let endpoint = free_endpoint();
    let receiver = open_session(&ZenohArgs::listening(&endpoint)).await.unwrap();
    let sender = open_session(&ZenohArgs::connecting(&endpoint)).await.unwrap();
    let keys = Keys::new(RUN).unwrap();
    let subscriber = receiver.declare_subscriber(keys.all_transitions()).await.unwrap();
    let key = keys.transitions("bench").unwrap();
    let payload = encode(&Message::Transitions(TransitionBatch::first_serves(RUN, "bench", BATCH)));
    tokio::time::sleep(Duration::from_millis(500)).await; // let the subscription propagate
    let consumer =
        tokio::spawn(async move {
            let mut transitions = 0usize;
            let mut started = None;
            while transitions < BATCH * BATCHES {
                let sample =
                    match tokio::time::timeout(Duration::from_secs(10), subscriber.recv_async())
                        .await
                    {
                        Ok(Ok(sample)) => sample,
                        _ => break,
                    };
                started.get_or_insert_with(Instant::now);
                if let Ok(Message::Transitions(b)) = receive(&sample.payload().to_bytes(), RUN) {
                    transitions += b.len();
                }
            }
            (transitions, started.map_or(0.0, |s| s.elapsed().as_secs_f64()))
        });
    for _ in 0..BATCHES {
        sender
            .put(&key, payload.clone())
            .congestion_control(CongestionControl::Block)
            .await
            .unwrap();
    }
    let (transitions, seconds) = consumer.await.unwrap();
    println!(
        "ingest: {transitions} of {} transitions in {seconds:.2} s: {:.2} M transitions/s decoded and validated ({} bytes per batch of {BATCH})",
        BATCH * BATCHES,
        transitions as f64 / seconds / 1e6,
        payload.len()
    );
}

async fn weight_latency() {
    let endpoint = free_endpoint();
    let publisher = open_session(&ZenohArgs::listening(&endpoint)).await.unwrap();
    let keys = Keys::new(RUN).unwrap();
    let (arrivals, mut delays) = tokio::sync::mpsc::unbounded_channel::<(u64, Instant)>();
    let mut sessions = Vec::new();
    for _ in 0..SUBSCRIBERS {
        let subscriber_session = open_session(&ZenohArgs::connecting(&endpoint)).await.unwrap();
        let subscriber = subscriber_session.declare_subscriber(keys.weights()).await.unwrap();
        let arrivals = arrivals.clone();
        tokio::spawn(async move {
            while let Ok(sample) = subscriber.recv_async().await {
                if let Ok(Message::Weights(w)) = receive(&sample.payload().to_bytes(), RUN) {
                    let _ = arrivals.send((w.version, Instant::now()));
                }
            }
        });
        sessions.push(subscriber_session);
    }
    tokio::time::sleep(Duration::from_millis(500)).await;
    let mut sent = Vec::with_capacity(SNAPSHOTS);
    let mut samples = Vec::with_capacity(SNAPSHOTS * SUBSCRIBERS);
    for version in 0..SNAPSHOTS as u64 {
        let payload = snapshot(version);
        sent.push(Instant::now());
        publisher.put(keys.weights(), payload).await.unwrap();
        // One snapshot in flight at a time, as a learner publishing every K updates would.
        let deadline = Instant::now() + Duration::from_secs(2);
        let mut arrived = 0;
        while arrived < SUBSCRIBERS {
            let left = deadline.saturating_duration_since(Instant::now());
            match tokio::time::timeout(left, delays.recv()).await {
                Ok(Some((v, at))) if v == version => {
                    samples.push(at.duration_since(sent[v as usize]).as_secs_f64() * 1e6);
                    arrived += 1;
                }
                Ok(Some(_)) => {}
                _ => break,
            }
        }
    }
    samples.sort_by(f64::total_cmp);
    let quantile = |q: f64| samples[((samples.len() as f64 - 1.0) * q) as usize];
    println!(
        "weights to {SUBSCRIBERS} subscribers ({} kB each): {} of {} arrivals, median {:.0} us, p99 {:.0} us",
        snapshot(0).len() / 1000,
        samples.len(),
        SNAPSHOTS * SUBSCRIBERS,
        quantile(0.5),
        quantile(0.99)
    );
}

#[tokio::main(flavor = "multi_thread", worker_threads = 2)]
async fn main() {
    ingest().await;
    weight_latency().await;
}
