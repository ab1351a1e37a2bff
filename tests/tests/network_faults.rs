//! Network faults across a veth pair into a network namespace (root only, skipped with a message
//! elsewhere): the actor in the namespace feeds the learner through added delay and loss (`tc
//! netem`, where the kernel has it), a slow link that drops what queues too long (`tc tbf`: a
//! token bucket), a link down for 1 s (within the sessions' lease, here 3 s:
//! the connection survives) and for 8 s (past it: the sessions close, and what the actor
//! publishes meanwhile has no route and is dropped by Zenoh). Training goes on after each, every transition
//! the actor sent is taken exactly once (it sends again what was not acknowledged; the learner
//! drops what it took already), and the time to recover is printed. Its own test binary: the
//! link stays down for seconds.

use std::process::Command;
use std::time::{Duration, Instant};
use tennis_e2e::*;

/// A Zenoh lease shorter than the default 10 s, so that an outage past it stays short.
const LEASE: &str = "{ transport: { link: { tx: { lease: 3000, keep_alive: 3 } } } }";
/// Enough that what the actor played while cut off does not end the run.
const MATCHES: u64 = 400;
/// Transitions per batch: small, so that what the actor plays while it does not hear the
/// learner (at most its outbox, 256 batches: about 70 matches) cannot end the run before the
/// link is back.
const BATCH: &str = "32";

/// Runs `tc` with arguments; true when it succeeded.
fn tc(namespace: Option<&str>, args: &[&str]) -> bool {
    let mut command = match namespace {
        Some(name) => {
            let mut command = Command::new("ip");
            command.args(["netns", "exec", name, "tc"]);
            command
        }
        None => Command::new("tc"),
    };
    command.args(args).output().is_ok_and(|out| out.status.success())
}

/// Both ends of the veth pair under the queueing discipline `qdisc` for 4 s: transitions must
/// keep arriving. False if the kernel lacks it.
fn impaired(namespace: &Namespace, observer: &Observer, qdisc: &[&str]) -> bool {
    let host = [&["qdisc", "add", "dev", &namespace.host_link, "root"], qdisc].concat();
    let peer = [&["qdisc", "add", "dev", &namespace.peer_link, "root"], qdisc].concat();
    if !(tc(None, &host) && tc(Some(&namespace.name), &peer)) {
        tc(None, &["qdisc", "del", "dev", &namespace.host_link, "root"]);
        return false;
    }
    let before = observer.learner_status(|_| true).transitions_received;
    std::thread::sleep(Duration::from_secs(4));
    let during = observer.learner_status(|_| true).transitions_received;
    println!("{}: {} transitions in 4 s", qdisc.join(" "), during - before);
    assert!(during > before, "no transition arrived through {}", qdisc.join(" "));
    tc(None, &["qdisc", "del", "dev", &namespace.host_link, "root"]);
    tc(Some(&namespace.name), &["qdisc", "del", "dev", &namespace.peer_link, "root"]);
    true
}

/// Seconds from now until the learner's transition count moves past `count`.
fn time_to_recover(observer: &Observer, count: u64) -> f64 {
    let since = Instant::now();
    observer.learner_status(|status| status.transitions_received > count);
    since.elapsed().as_secs_f64()
}

/// The link down for `seconds`, then up: how long the learner took to get transitions again.
fn outage(namespace: &Namespace, observer: &Observer, seconds: u64) -> f64 {
    namespace.set_link(false);
    std::thread::sleep(Duration::from_secs(seconds));
    let before = observer.learner_status(|_| true).transitions_received;
    namespace.set_link(true);
    let recovered = time_to_recover(observer, before);
    println!("link down {seconds} s: transitions again {recovered:.2} s after the link came up");
    recovered
}

#[test]
fn training_goes_on_through_delay_loss_and_a_link_down_with_every_transition_taken_once() {
    let Some(namespace) = Namespace::create(0) else {
        println!("skipped: creating a network namespace and a veth pair needs root (and `ip`)");
        return;
    };
    let run = Run::new("netfault");
    let port = run.endpoint.rsplit(':').next().unwrap().to_string();
    let across = format!("tcp/{}:{port}", namespace.host_address);
    let lease = run.dir.join("lease.json5");
    std::fs::write(&lease, LEASE).unwrap();
    let lease = lease.to_str().unwrap();
    // The learner also listens on loopback, where the observer connects (unaffected by the link).
    let mut learner = run.learner("learner", MATCHES, &["--listen", &across, "--config", lease]);
    learner.wait_for_log("serving");
    let observer = Observer::connect(&run.endpoint, &run.run_id);
    let mut args = run.actor_args("remote", &across);
    args.extend(["--config", lease, "--batch", BATCH].map(String::from));
    let mut actor = Process::start_with(
        &run.dir,
        "actor-in-namespace",
        namespace.exec(&binary("tennis-actor")).args(&args),
    );
    let start = observer.learner_status(|status| status.transitions_received > 0);

    let netem: &[&str] = &["netem", "delay", "40ms", "10ms", "loss", "3%"];
    if !impaired(&namespace, &observer, netem) {
        println!("skipped delay and loss: this kernel has no netem queueing discipline");
    }
    // 4 Mbit/s, and a packet that would queue for more than 20 ms is dropped.
    let tbf: &[&str] = &["tbf", "rate", "4mbit", "burst", "16kb", "latency", "20ms"];
    if !impaired(&namespace, &observer, tbf) {
        println!("skipped the slow link: no `tc`, or this kernel has no tbf queueing discipline");
    }
    let short = outage(&namespace, &observer, 1);
    let long = outage(&namespace, &observer, 8);
    learner.wait_success();
    actor.wait_success();

    let (learner_log, actor_log) = (learner.log(), actor.log());
    let received = field(&learner_log, "transitions").expect("the learner's transitions") as u64;
    let acknowledged = reported(&actor_log, "transitions_acknowledged");
    let waiting = reported(&actor_log, "transitions_unacknowledged");
    let sent = reported(&actor_log, "steps");
    println!(
        "sent {sent} transitions: the learner took {received} (from {}), acknowledged \
         {acknowledged}, {waiting} sent after the run was over; sent again: {} messages; \
         dropped as duplicates: {}, as early: {}; recovery: {short:.2} s and {long:.2} s",
        start.transitions_received,
        reported(&actor_log, "resent"),
        field(&learner_log, "duplicates").unwrap_or(-1.0),
        field(&learner_log, "early").unwrap_or(-1.0),
    );
    assert_eq!(acknowledged + waiting, sent, "every transition sent is acknowledged or waiting");
    assert_eq!(received, acknowledged, "the learner took each acknowledged transition once");
    assert!(reported(&actor_log, "resent") > 0, "the long outage needed nothing sent again?");
    // Every match of the run was counted once.
    assert_eq!(match_indices(&run.train_log()), (0..MATCHES).collect::<Vec<u64>>());
    assert!(!learner_log.contains("rejected={\""), "{learner_log}");
    assert!(long < 30.0 && short < 30.0, "recovery took {short:.1} s and {long:.1} s");
}
