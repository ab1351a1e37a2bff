//! Scale with real processes (root only, skipped with a message elsewhere): four hosts of four
//! actors, each host a network namespace behind its own router (launch/zenoh/host-router.json5,
//! its actors its clients on the host's loopback, as launch/actors.sh starts them), the hub
//! router, the learner and the evaluator on this side, the learner in a namespace of its own so
//! that its link's counters are its traffic. Measured on each link: the bytes that cross to a host
//! per weight snapshot are one copy of it, not one per actor, and the learner sends one copy
//! whatever the number of hosts and actors. Then one host's link is cut past the sessions' lease:
//! the others train on, and when it comes back its actors send again what was not acknowledged.
//! At the end every match is logged once and every actor's sent = acknowledged = taken. Its own
//! test binary: 16 actors, five routers, a learner and an evaluator on two cores.

use std::path::PathBuf;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};
use tennis_e2e::*;
use zenoh::Wait;

const HOSTS: u8 = 4;
const ACTORS_PER_HOST: usize = 4;
/// Enough that the run outlasts the cut by far: at a tenth of the paper's replay ratio the
/// other twelve actors would finish 1200 matches while one host is cut off (seen in CI).
const MATCHES: u64 = 4000;
/// How long the host's link stays down: past the lease, so its sessions close.
const CUT: Duration = Duration::from_secs(6);
/// How long the bytes are counted while every actor plays.
const WINDOW: Duration = Duration::from_secs(6);

fn shipped_config(name: &str) -> String {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../launch/zenoh").join(name);
    path.canonicalize().expect("a shipped configuration").to_str().unwrap().to_string()
}

/// The shipped configuration with a Zenoh lease shorter than the default 10 s merged in (3 s: a
/// cut past it stays short), written into the run's directory.
fn with_lease(run: &Run, name: &str) -> String {
    let shipped = std::fs::read_to_string(shipped_config(name)).unwrap();
    let body = shipped.lines().filter(|l| !l.trim_start().starts_with("//")).collect::<String>();
    let merged = body.trim().trim_end_matches('}').trim().trim_end_matches(',').to_string()
        + ", transport: { link: { tx: { lease: 3000, keep_alive: 3 } } } }";
    let path = run.dir.join(format!("lease-{name}"));
    std::fs::write(&path, merged).unwrap();
    path.to_str().unwrap().to_string()
}

/// Counts the bytes of the weight snapshots the hub forwards to a subscriber beside it.
struct SnapshotMeter {
    snapshots: Arc<AtomicU64>,
    bytes: Arc<AtomicU64>,
    _subscriber: zenoh::pubsub::Subscriber<()>,
}

impl SnapshotMeter {
    fn new(observer: &Observer) -> SnapshotMeter {
        let (snapshots, bytes) = (Arc::new(AtomicU64::new(0)), Arc::new(AtomicU64::new(0)));
        let (s, b) = (snapshots.clone(), bytes.clone());
        let subscriber = observer
            .session()
            .declare_subscriber(observer.keys().weights())
            .callback(move |sample| {
                s.fetch_add(1, Ordering::Relaxed);
                b.fetch_add(sample.payload().len() as u64, Ordering::Relaxed);
            })
            .wait()
            .unwrap();
        SnapshotMeter { snapshots, bytes, _subscriber: subscriber }
    }

    fn read(&self) -> (u64, u64) {
        (self.snapshots.load(Ordering::Relaxed), self.bytes.load(Ordering::Relaxed))
    }
}

/// A host: its namespace, its router and its actors.
struct Host {
    namespace: Namespace,
    router: Process,
    actors: Vec<Process>,
}

impl Host {
    fn start(run: &Run, index: u8, namespace: Namespace, hub_port: &str) -> Host {
        let hub = format!("tcp/{}:{hub_port}", namespace.host_address);
        let config = with_lease(run, "host-router.json5");
        let router = Process::start_with(
            &run.dir,
            &format!("router-h{index}"),
            namespace.exec(&binary("tennis-router")).args(["--config", &config, "--connect", &hub]),
        );
        router.wait_for_log("routing");
        let client = shipped_config("client.json5");
        let actors = (1..=ACTORS_PER_HOST)
            .map(|i| {
                let id = format!("h{index}-{i}");
                let mut args = run.actor_args(&id, "tcp/127.0.0.1:7447");
                args.extend(["--config".to_string(), client.clone()]);
                Process::start_with(
                    &run.dir,
                    &id,
                    namespace.exec(&binary("tennis-actor")).args(&args),
                )
            })
            .collect();
        Host { namespace, router, actors }
    }
}

#[test]
fn hosts_behind_their_routers_get_one_copy_of_each_snapshot_and_survive_a_cut_link() {
    let Some(learner_side) = Namespace::create(0) else {
        println!("skipped: network namespaces and veth pairs need root (and `ip`)");
        return;
    };
    let namespaces: Vec<Namespace> =
        (1..=HOSTS).map(|i| Namespace::create(i).expect("a host's namespace")).collect();
    let run = Run::new("scale");
    let hub_port = run.endpoint.rsplit(':').next().unwrap().to_string();
    let mut hub_args = vec!["--config".to_string(), with_lease(&run, "router.json5")];
    hub_args.extend(["--listen".to_string(), run.endpoint.clone()]);
    for namespace in std::iter::once(&learner_side).chain(&namespaces) {
        hub_args
            .extend(["--listen".to_string(), format!("tcp/{}:{hub_port}", namespace.host_address)]);
    }
    let hub_args: Vec<&str> = hub_args.iter().map(String::as_str).collect();
    let hub = Process::start(&run.dir, "hub", "tennis-router", &hub_args);
    hub.wait_for_log("routing");

    let client = with_lease(&run, "client.json5");
    let learner_hub = format!("tcp/{}:{hub_port}", learner_side.host_address);
    // A tenth of the paper's replay ratio: what is measured here is the transport, and at one
    // update per transition the learner on two cores shared with 16 actors sets the pace (the
    // cut host's backlog alone would hold the others paused for minutes).
    let mut args = run.learner_args(
        MATCHES,
        &["--config", &client, "--connect", &learner_hub, "--updates-per-transition", "0.1"],
    );
    let listen = args.iter().position(|a| a == "--listen").unwrap();
    args.drain(listen..listen + 2);
    let mut learner = Process::start_with(
        &run.dir,
        "learner",
        learner_side.exec(&binary("tennis-learner")).args(&args),
    );
    learner.wait_for_log("serving");
    let observer = Observer::connect(&run.endpoint, &run.run_id);
    let meter = SnapshotMeter::new(&observer);
    let zenoh = ["--config", &client, "--connect", &run.endpoint];
    let mut evaluator = run.evaluator(&zenoh, 1_000_000_000);

    let mut hosts: Vec<Host> = namespaces
        .into_iter()
        .enumerate()
        .map(|(i, namespace)| Host::start(&run, i as u8 + 1, namespace, &hub_port))
        .collect();
    let everyone = usize::from(HOSTS) * ACTORS_PER_HOST;
    observer.learner_status(|s| s.actors_seen as usize == everyone);

    // Every actor plays: the bytes on each link against the snapshots the hub forwards.
    let links = |hosts: &[Host]| -> Vec<(u64, u64)> {
        hosts.iter().map(|h| h.namespace.link_bytes()).collect()
    };
    let (learner_before, before, metered_before) =
        (learner_side.link_bytes(), links(&hosts), meter.read());
    std::thread::sleep(WINDOW);
    let (learner_after, after, metered_after) =
        (learner_side.link_bytes(), links(&hosts), meter.read());
    let snapshots = metered_after.0 - metered_before.0;
    let snapshot_bytes = (metered_after.1 - metered_before.1) as f64;
    assert!(snapshots >= 5, "only {snapshots} snapshots in {WINDOW:?}");
    let per_snapshot = snapshot_bytes / snapshots as f64;
    // Into a host: its share of the snapshots, the flow signal and the status (and TCP/IP headers).
    let copies: Vec<f64> =
        before.iter().zip(&after).map(|(b, a)| (a.0 - b.0) as f64 / snapshot_bytes).collect();
    // Out of the learner: snapshots, flow, status.
    let learner_copies = (learner_after.1 - learner_before.1) as f64 / snapshot_bytes;
    println!(
        "{HOSTS} hosts x {ACTORS_PER_HOST} actors: {snapshots} snapshots of {per_snapshot:.0} B in \
         {WINDOW:?}; bytes into each host per snapshot byte: {copies:.2?} (one per actor would be \
         {ACTORS_PER_HOST}); out of the learner: {learner_copies:.2} (one per actor would be {everyone})",
    );
    for (host, copy) in copies.iter().enumerate() {
        assert!((0.9..1.5).contains(copy), "host {}: {copy:.2} copies of each snapshot", host + 1);
    }
    assert!((0.9..1.5).contains(&learner_copies), "the learner sent {learner_copies:.2} copies");

    // The last host's link cut past the lease: the others train on.
    let cut = hosts.last().unwrap();
    cut.namespace.set_link(false);
    let during = observer.learner_status(|_| true).transitions_received;
    std::thread::sleep(CUT);
    let later = observer.learner_status(|_| true).transitions_received;
    println!(
        "link of host {HOSTS} down {CUT:?}: the learner took {} transitions meanwhile",
        later - during
    );
    assert!(later > during, "the other hosts stopped training while one was cut off");
    assert!(!learner.exited(), "the run ended while a host was cut off: give it more matches");
    let (_, received_before) = cut.namespace.link_bytes();
    cut.namespace.set_link(true);
    let since = Instant::now();
    wait_until("the cut host's transitions again", || {
        std::thread::sleep(Duration::from_millis(20));
        (cut.namespace.link_bytes().1 > received_before + 200_000).then_some(())
    });
    let recovered = since.elapsed().as_secs_f64();
    println!("host {HOSTS}: transitions flowing again {recovered:.2} s after its link came back");

    let mut peaks = (0f64, 0f64);
    wait_until("the learner to finish", || {
        let learner_now = resident_mib(learner.pid()).map_or(0.0, |m| m.1);
        let hub_now = resident_mib(hub.pid()).map_or(0.0, |m| m.1);
        peaks = (peaks.0.max(learner_now), peaks.1.max(hub_now));
        std::thread::sleep(Duration::from_millis(100));
        learner.exited().then_some(())
    });
    learner.wait_success();
    evaluator.wait_success();
    println!("peak resident memory: learner {:.0} MiB, hub router {:.0} MiB", peaks.0, peaks.1);
    let learner_log = learner.log();
    let taken = field(&learner_log, "transitions").expect("the learner's transitions") as u64;
    let (flows, flow_bytes) = (field(&learner_log, "flows"), field(&learner_log, "flow_bytes"));
    let (flows, flow_bytes) = (flows.expect("flow signals"), flow_bytes.expect("their bytes"));
    let seconds = field(&learner_log, "seconds").expect("the learner's seconds");
    println!(
        "flow signals: {:.0} a second of {:.0} B ({:.0} B per actor), {:.1} kB/s out of the learner",
        flows / seconds,
        flow_bytes / flows,
        flow_bytes / flows / everyone as f64,
        flow_bytes / seconds / 1e3
    );
    let (mut acknowledged, mut resent) = (0, vec![0; hosts.len()]);
    for (h, host) in hosts.iter_mut().enumerate() {
        for actor in &mut host.actors {
            actor.wait_success();
            let log = actor.log();
            let (sent, acked) =
                (reported(&log, "steps"), reported(&log, "transitions_acknowledged"));
            let waiting = reported(&log, "transitions_unacknowledged");
            assert_eq!(
                acked + waiting,
                sent,
                "every transition sent is acknowledged or waiting: {log}"
            );
            acknowledged += acked;
            resent[h] += reported(&log, "resent");
        }
        host.router.terminate();
    }
    hub.terminate();
    println!(
        "{MATCHES} matches, each logged once; the learner took {taken} transitions, the actors' \
         acknowledged sum to {acknowledged}; messages sent again by host: {resent:?}"
    );
    assert_eq!(taken, acknowledged, "the learner took each acknowledged transition once");
    assert!(resent[usize::from(HOSTS) - 1] > 0, "the cut host sent nothing again?");
    assert_eq!(match_indices(&run.train_log()), (0..MATCHES).collect::<Vec<u64>>());
    assert!(!learner_log.contains("rejected={\""), "{learner_log}");
    assert!(recovered < 30.0, "recovery took {recovered:.1} s");
}
