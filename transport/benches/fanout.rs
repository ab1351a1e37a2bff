//! Weight-snapshot fan-out through routers (run with `cargo bench -p tennis-transport --bench
//! fanout`): a publisher sends snapshots of a dueling network's size (145 kB) at 10 a second with
//! the learner's congestion control (drop, latest wins) to N subscriber sessions (1, 16, 64,
//! 256), all clients of routers on 127.0.0.1, in two topologies:
//! - one router: the publisher and every subscriber its clients;
//! - a two-level tree: the publisher a client of a hub router, ceil(sqrt(N)) leaf routers
//!   connected to the hub (an actor host's router each), the subscribers shared among them.
//!
//! For each: the delay from publishing to each arrival (p50, p99) and the share of the N x 40
//! arrivals delivered; then 256 subscribers through one router at 10 to 300 snapshots a second. Every session lives in this process (Zenoh's runtime is shared), so the
//! figures include the subscribers' own work on the same two cores. Stops by itself.

use std::net::TcpListener;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex, OnceLock};
use std::time::{Duration, Instant};
use zenoh::qos::CongestionControl;
use zenoh::Wait;

const KEY: &str = "tennis/fanout-bench/weights";
const SNAPSHOT_BYTES: usize = 145_393;
const SNAPSHOTS: u64 = 40;
const RATE_HZ: f64 = 10.0;
/// The rates tried with 256 subscribers through one router, to find where it stops keeping up.
const RATES_HZ: [f64; 4] = [10.0, 30.0, 100.0, 300.0];
const SUBSCRIBERS: [usize; 4] = [1, 16, 64, 256];

fn origin() -> Instant {
    static ORIGIN: OnceLock<Instant> = OnceLock::new();
    *ORIGIN.get_or_init(Instant::now)
}

fn free_endpoint() -> String {
    let port = TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port();
    format!("tcp/127.0.0.1:{port}")
}

fn config(mode: &str, listen: Option<&str>, connect: Option<&str>) -> zenoh::Config {
    let mut config = zenoh::Config::default();
    config.insert_json5("mode", &format!("{mode:?}")).unwrap();
    config.insert_json5("scouting/multicast/enabled", "false").unwrap();
    let list = |e: Option<&str>| e.map_or("[]".to_string(), |e| format!("[{e:?}]"));
    config.insert_json5("listen/endpoints", &list(listen)).unwrap();
    config.insert_json5("connect/endpoints", &list(connect)).unwrap();
    config
}

fn open(config: zenoh::Config) -> zenoh::Session {
    zenoh::open(config).wait().unwrap()
}

/// A router listening on a free loopback port (connected to `parent` if given), and its endpoint.
fn router(parent: Option<&str>) -> (zenoh::Session, String) {
    let endpoint = free_endpoint();
    (open(config("router", Some(&endpoint), parent)), endpoint)
}

struct Outcome {
    p50_ms: f64,
    p99_ms: f64,
    delivered: f64,
}

/// `subscribers` clients spread over `leaves` (each subscriber's router endpoint), one publisher.
fn measure(publish_to: &str, leaves: &[String], subscribers: usize, rate_hz: f64) -> Outcome {
    let delays = Arc::new(Mutex::new(Vec::<f64>::with_capacity(subscribers * SNAPSHOTS as usize)));
    let arrivals = Arc::new(AtomicU64::new(0));
    let mut sessions = Vec::with_capacity(subscribers);
    let mut handles = Vec::with_capacity(subscribers);
    for i in 0..subscribers {
        let session = open(config("client", None, Some(&leaves[i % leaves.len()])));
        let (delays, arrivals) = (delays.clone(), arrivals.clone());
        let subscriber = session
            .declare_subscriber(KEY)
            .callback(move |sample| {
                let bytes = sample.payload().to_bytes();
                let sent = u64::from_le_bytes(bytes[..8].try_into().unwrap());
                let now = origin().elapsed().as_nanos() as u64;
                delays.lock().unwrap().push((now - sent) as f64 / 1e6);
                arrivals.fetch_add(1, Ordering::Relaxed);
            })
            .wait()
            .unwrap();
        handles.push(subscriber);
        sessions.push(session);
    }
    let publisher = open(config("client", None, Some(publish_to)));
    std::thread::sleep(Duration::from_secs(2)); // let the subscriptions propagate
    let mut payload = vec![7u8; SNAPSHOT_BYTES];
    let period = Duration::from_secs_f64(1.0 / rate_hz);
    let start = Instant::now();
    for n in 0..SNAPSHOTS {
        let at = start + period * n as u32;
        std::thread::sleep(at.saturating_duration_since(Instant::now()));
        payload[..8].copy_from_slice(&(origin().elapsed().as_nanos() as u64).to_le_bytes());
        publisher
            .put(KEY, payload.clone())
            .congestion_control(CongestionControl::Drop)
            .wait()
            .unwrap();
    }
    // Whatever is still queued arrives within a couple of seconds, or was dropped.
    let expected = subscribers as u64 * SNAPSHOTS;
    let drain = Instant::now() + Duration::from_secs(5);
    while arrivals.load(Ordering::Relaxed) < expected && Instant::now() < drain {
        std::thread::sleep(Duration::from_millis(20));
    }
    drop(handles);
    for session in sessions.into_iter().chain([publisher]) {
        session.close().wait().unwrap();
    }
    let mut delays = delays.lock().unwrap().clone();
    delays.sort_by(f64::total_cmp);
    let quantile = |q: f64| delays.get(((delays.len() as f64 - 1.0) * q) as usize).copied();
    Outcome {
        p50_ms: quantile(0.5).unwrap_or(f64::NAN),
        p99_ms: quantile(0.99).unwrap_or(f64::NAN),
        delivered: delays.len() as f64 / expected as f64,
    }
}

fn main() {
    origin();
    println!(
        "snapshots of {SNAPSHOT_BYTES} B at {RATE_HZ} a second, {SNAPSHOTS} of them, to N \
         subscriber sessions (drop congestion control):\n"
    );
    println!("| subscribers | topology | routers | p50 ms | p99 ms | delivered |");
    println!("|---|---|---|---|---|---|");
    for subscribers in SUBSCRIBERS {
        let (hub, hub_endpoint) = router(None);
        let one = measure(&hub_endpoint, std::slice::from_ref(&hub_endpoint), subscribers, RATE_HZ);
        hub.close().wait().unwrap();
        println!(
            "| {subscribers} | one router | 1 | {:.1} | {:.1} | {:.1}% |",
            one.p50_ms,
            one.p99_ms,
            100.0 * one.delivered
        );
        let (hub, hub_endpoint) = router(None);
        let leaf_count = (subscribers as f64).sqrt().ceil() as usize;
        let leaves: Vec<(zenoh::Session, String)> =
            (0..leaf_count).map(|_| router(Some(&hub_endpoint))).collect();
        let endpoints: Vec<String> = leaves.iter().map(|(_, e)| e.clone()).collect();
        std::thread::sleep(Duration::from_secs(1)); // the leaves join the hub
        let tree = measure(&hub_endpoint, &endpoints, subscribers, RATE_HZ);
        for (leaf, _) in leaves {
            leaf.close().wait().unwrap();
        }
        hub.close().wait().unwrap();
        println!(
            "| {subscribers} | hub and {leaf_count} leaves | {} | {:.1} | {:.1} | {:.1}% |",
            leaf_count + 1,
            tree.p50_ms,
            tree.p99_ms,
            100.0 * tree.delivered
        );
    }
    let subscribers = 256;
    println!("\n{subscribers} subscribers through one router, faster:\n");
    println!("| snapshots a second | MB/s out of the router | p50 ms | p99 ms | delivered |");
    println!("|---|---|---|---|---|");
    for rate in RATES_HZ {
        let (hub, hub_endpoint) = router(None);
        let fast = measure(&hub_endpoint, std::slice::from_ref(&hub_endpoint), subscribers, rate);
        hub.close().wait().unwrap();
        println!(
            "| {rate} | {:.0} | {:.1} | {:.1} | {:.1}% |",
            rate * (subscribers * SNAPSHOT_BYTES) as f64 / 1e6,
            fast.p50_ms,
            fast.p99_ms,
            100.0 * fast.delivered
        );
    }
}
