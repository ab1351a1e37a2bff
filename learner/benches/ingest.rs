//! The learner's ingest rate with training off (run with `cargo bench -p tennis-learner --bench
//! ingest`): actor-side sessions (1, 16 and 64, each with its own key as actors have) publish
//! batches of 256 transitions with blocking congestion control, each connected straight to a
//! learner-side session listening on 127.0.0.1 that receives, decodes, validates and inserts every
//! transition into the replay buffer, the path `tennis-learner run` takes. Every session lives in
//! this process, on the same two cores. Stops by itself.

use std::net::TcpListener;
use std::time::{Duration, Instant};
use tennis_learner::{Keeping, Learner, TrainConfig};
use tennis_protocol::*;
use tennis_transport::{open_session_blocking, ZenohArgs};
use zenoh::qos::CongestionControl;
use zenoh::Wait;

const RUN: &str = "ingest-bench";
const BATCH: usize = 256;
const BATCHES: usize = 8000;
const PUBLISHERS: [usize; 3] = [1, 16, 64];

/// Transitions a second taken in from `publishers` sessions sharing `BATCHES` batches.
fn ingest(publishers: usize) -> f64 {
    let port = TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port();
    let endpoint = format!("tcp/127.0.0.1:{port}");
    let receiver = open_session_blocking(&ZenohArgs::listening(&endpoint)).unwrap();
    let keys = Keys::new(RUN).unwrap();
    let subscriber = receiver.declare_subscriber(keys.all_transitions()).wait().unwrap();
    let directory = std::env::temp_dir().join(format!("tennis-ingest-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&directory);
    let mut learner = Learner::create(
        &directory,
        RUN,
        TrainConfig::default(),
        Keeping::every(100),
        Default::default(),
    )
    .unwrap();
    let senders: Vec<_> = (0..publishers)
        .map(|_| open_session_blocking(&ZenohArgs::connecting(&endpoint)).unwrap())
        .collect();
    std::thread::sleep(Duration::from_millis(1000)); // let the subscription propagate
    let threads: Vec<_> = senders
        .into_iter()
        .enumerate()
        .map(|(i, sender)| {
            let actor = format!("bench-{i}");
            let key = keys.transitions(&actor).unwrap();
            let payload =
                encode(&Message::Transitions(TransitionBatch::first_serves(RUN, &actor, BATCH)));
            std::thread::spawn(move || {
                for _ in 0..BATCHES / publishers {
                    sender
                        .put(&key, payload.clone())
                        .congestion_control(CongestionControl::Block)
                        .wait()
                        .unwrap();
                }
                sender
            })
        })
        .collect();
    let total = BATCH * (BATCHES / publishers) * publishers;
    let mut started = None;
    let mut inserted = 0usize;
    while inserted < total {
        let Ok(Some(sample)) = subscriber.recv_timeout(Duration::from_secs(10)) else { break };
        started.get_or_insert_with(Instant::now);
        if let Ok(Message::Transitions(batch)) = receive(&sample.payload().to_bytes(), RUN) {
            learner.insert(&batch);
            inserted += batch.len();
        }
    }
    let seconds = started.map_or(0.0, |s| s.elapsed().as_secs_f64());
    for thread in threads {
        thread.join().unwrap().close().wait().unwrap();
    }
    receiver.close().wait().unwrap();
    std::fs::remove_dir_all(&directory).unwrap();
    assert_eq!(inserted, total, "every transition arrives (blocking congestion control)");
    inserted as f64 / seconds
}

fn main() {
    println!("learner ingest from many publishers, training off (received, decoded, validated and inserted into the replay buffer):\n");
    println!("| publishers | transitions | M transitions/s |");
    println!("|---|---|---|");
    for publishers in PUBLISHERS {
        let rate = ingest(publishers);
        println!(
            "| {publishers} | {} | {:.2} |",
            BATCH * (BATCHES / publishers) * publishers,
            rate / 1e6
        );
    }
}
