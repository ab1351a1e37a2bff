//! The learner's ingest rate with training off (run with `cargo bench -p tennis-learner --bench
//! ingest`): one actor-side session publishes batches of 256 transitions with blocking congestion
//! control to a learner-side session on 127.0.0.1, which receives, decodes, validates and inserts
//! every transition into the replay buffer, the path `tennis-learner run` takes. Stops by itself.

use std::net::TcpListener;
use std::time::{Duration, Instant};
use tennis_learner::{Learner, TrainConfig};
use tennis_protocol::*;
use tennis_transport::{open_session_blocking, ZenohArgs};
use zenoh::qos::CongestionControl;
use zenoh::Wait;

const RUN: &str = "ingest-bench";
const BATCH: usize = 256;
const BATCHES: usize = 8000;

fn main() {
    let port = TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port();
    let endpoint = format!("tcp/127.0.0.1:{port}");
    let receiver = open_session_blocking(&ZenohArgs::listening(&endpoint)).unwrap();
    let sender = open_session_blocking(&ZenohArgs::connecting(&endpoint)).unwrap();
    let keys = Keys::new(RUN).unwrap();
    let subscriber = receiver.declare_subscriber(keys.all_transitions()).wait().unwrap();
    let directory = std::env::temp_dir().join(format!("tennis-ingest-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&directory);
    let mut learner =
        Learner::create(&directory, RUN, TrainConfig::default(), 100, Default::default()).unwrap();
    let payload = encode(&Message::Transitions(TransitionBatch::first_serves(RUN, "bench", BATCH)));
    std::thread::sleep(Duration::from_millis(500)); // let the subscription propagate
    let key = keys.transitions("bench").unwrap();
    let publisher = std::thread::spawn(move || {
        for _ in 0..BATCHES {
            sender
                .put(&key, payload.clone())
                .congestion_control(CongestionControl::Block)
                .wait()
                .unwrap();
        }
        sender
    });
    let mut started = None;
    let mut inserted = 0usize;
    while inserted < BATCH * BATCHES {
        let Ok(Some(sample)) = subscriber.recv_timeout(Duration::from_secs(10)) else { break };
        started.get_or_insert_with(Instant::now);
        if let Ok(Message::Transitions(batch)) = receive(&sample.payload().to_bytes(), RUN) {
            learner.insert(&batch);
            inserted += batch.len();
        }
    }
    let seconds = started.map_or(0.0, |s| s.elapsed().as_secs_f64());
    let _ = publisher.join();
    println!(
        "learner ingest, training off: {inserted} of {} transitions in {seconds:.2} s: {:.2} M transitions/s received, decoded, validated and inserted into the replay buffer",
        BATCH * BATCHES,
        inserted as f64 / seconds / 1e6
    );
    std::fs::remove_dir_all(&directory).unwrap();
}
