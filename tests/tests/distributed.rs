//! The distributed system end to end: real learner, actor and evaluator processes with real Zenoh
//! sessions on 127.0.0.1 (one test also across a veth pair into a network namespace), on small
//! budgets (short matches, few of them). Every wait has a deadline and every process is stopped
//! by its pid, so each test ends by itself.

use std::path::{Path, PathBuf};
use std::process::Command;
use tennis_e2e::*;
use tennis_protocol::{Header, Message, TransitionBatch};

/// Short matches keep the tests quick: each is truncated after this many agent shots.
const MAX_STEPS: &str = "120";

struct Run {
    dir: PathBuf,
    run_id: String,
    endpoint: String,
}

impl Run {
    fn new(test: &str) -> Run {
        Run { dir: scratch(test), run_id: format!("e2e-{test}"), endpoint: free_endpoint() }
    }

    fn run_dir(&self) -> PathBuf {
        self.dir.join("runs").join(&self.run_id)
    }

    fn learner_args(&self, matches: u64, extra: &[&str]) -> Vec<String> {
        let mut args: Vec<String> = [
            "run",
            "--run-id",
            &self.run_id,
            "--runs-dir",
            self.dir.join("runs").to_str().unwrap(),
            "--listen",
            &self.endpoint,
            "--matches",
            &matches.to_string(),
            "--max-steps",
            MAX_STEPS,
            "--status-every",
            "0.5",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        args.extend(extra.iter().map(|s| s.to_string()));
        args
    }

    fn learner(&self, name: &str, matches: u64, extra: &[&str]) -> Process {
        let args = self.learner_args(matches, extra);
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        Process::start(&self.dir, name, "tennis-learner", &args)
    }

    /// A serving learner and an observer known to be connected to it (it has had a status), so
    /// a short run cannot end before the observer hears from it.
    fn observed_learner(&self, matches: u64) -> (Process, Observer) {
        let learner = self.learner("learner", matches, &[]);
        learner.wait_for_log("serving");
        let observer = Observer::connect(&self.endpoint, &self.run_id);
        observer.learner_status(|_| true);
        (learner, observer)
    }

    fn actor_args(&self, id: &str, endpoint: &str) -> Vec<String> {
        let args = ["--run-id", &self.run_id, "--actor-id", id, "--connect", endpoint];
        let mut args: Vec<String> = args.iter().map(|s| s.to_string()).collect();
        args.extend(["--lockstep", "4", "--status-every", "1"].iter().map(|s| s.to_string()));
        args
    }

    fn actor(&self, log_name: &str, id: &str) -> Process {
        let args = self.actor_args(id, &self.endpoint);
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        Process::start(&self.dir, log_name, "tennis-actor", &args)
    }

    fn train_log(&self) -> Vec<String> {
        lines(&self.run_dir().join("train.jsonl"))
    }
}

/// The value of `name=` (or `name: `) in a log line.
fn field(log: &str, name: &str) -> Option<f64> {
    [format!("{name}="), format!("{name}: ")].iter().find_map(|key| {
        let start = log.rfind(key.as_str())? + key.len();
        let value: String = log[start..]
            .chars()
            .skip_while(|c| *c == '"')
            .take_while(|c| c.is_ascii_digit() || *c == '.' || *c == 'e' || *c == '-')
            .collect();
        value.parse().ok()
    })
}

fn match_indices(train_log: &[String]) -> Vec<u64> {
    train_log
        .iter()
        .map(|line| field(&line.replace(':', "="), "\"match\"").expect("a match index") as u64)
        .collect()
}

#[test]
fn weights_flow_to_two_actors_and_the_evaluator_and_the_rate_limiter_holds() {
    let run = Run::new("flow");
    let (mut learner, observer) = run.observed_learner(16);
    let mut evaluator = Process::start(
        &run.dir,
        "evaluator",
        "tennis-evaluator",
        &[
            "watch",
            "--run-id",
            &run.run_id,
            "--runs-dir",
            run.dir.join("runs").to_str().unwrap(),
            "--connect",
            &run.endpoint,
            "--skills",
            "0.5",
            "--matches",
            "8",
            "--every-updates",
            "500",
        ],
    );
    let mut actors = [run.actor("actor-1", "a1"), run.actor("actor-2", "a2")];
    let status = observer.learner_status(|s| s.actors_seen == 2);
    assert!(status.rejected.is_empty(), "{:?}", status.rejected);
    learner.wait_success();
    for actor in &mut actors {
        actor.wait_success();
        let log = actor.log();
        assert!(log.contains("training_over: true"), "{} did not see the end:\n{log}", actor.name);
        let applied = field(&log, "snapshots_applied").unwrap();
        assert!(applied > 1.0, "{} applied {applied} snapshots", actor.name);
        assert!(field(&log, "batches").unwrap() > 0.0);
    }
    assert_eq!(match_indices(&run.train_log()), (0..16).collect::<Vec<_>>());
    // One gradient step per transition received once the buffer holds a batch (128), as in the
    // paper's loop: the learner pays what it owes before it stops.
    let log = learner.log();
    let (updates, transitions) = (field(&log, "updates").unwrap(), field(&log, "transitions"));
    assert_eq!(Some(updates + 127.0), transitions, "updates and transitions");
    evaluator.wait_success();
    let evaluations = lines(&run.run_dir().join("eval.jsonl"));
    assert!(evaluations.len() >= 2, "{} sweeps", evaluations.len());
    assert!(evaluations.last().unwrap().contains("\"training_over\":true"));
    let report = std::fs::read_to_string(run.run_dir().join("eval-report.md")).unwrap();
    for row in ["| random | 0.50 |", "| oracle | 0.50 |", "(the final weights)"] {
        assert!(report.contains(row), "the report lacks {row:?}:\n{report}");
    }
    let events = std::fs::read_dir(run.run_dir().join("eval-tensorboard")).unwrap().count();
    assert_eq!(events, 1);
}

#[test]
fn a_late_actor_gets_the_weights_by_query_without_waiting_for_a_publication() {
    let run = Run::new("late");
    // No snapshot is published after the first one: a late actor can only get weights by asking.
    let mut learner = run.learner("learner", 1000, &["--publish-every", "1000000000"]);
    learner.wait_for_log("serving");
    std::thread::sleep(std::time::Duration::from_millis(1500));
    let launched = std::time::Instant::now();
    let mut actor = run.actor("actor", "late");
    let log = actor.wait_for_log("first weights");
    let seconds = field(&log, "seconds").unwrap();
    println!(
        "the late actor had its weights {seconds:.3} s after its session opened, {:.3} s after \
         it was launched (its log polled every 20 ms)",
        launched.elapsed().as_secs_f64()
    );
    assert_eq!(field(&log, "version"), Some(0.0));
    // Both stop cleanly on SIGTERM; the learner leaves a final checkpoint.
    actor.terminate();
    actor.wait_success();
    learner.terminate();
    learner.wait_success();
    let checkpoint = latest_checkpoint(&run.run_dir().join("checkpoints"));
    assert!(checkpoint.join("checkpoint.json").exists(), "{}", checkpoint.display());
}

#[test]
fn an_actor_killed_and_restarted_mid_run_rejoins() {
    let run = Run::new("restart");
    let (mut learner, observer) = run.observed_learner(60);
    let mut steady = run.actor("actor-steady", "steady");
    let mut first = run.actor("actor-first-life", "phoenix");
    observer.learner_status(|s| s.actors_seen == 2 && s.transitions_received > 400);
    first.kill();
    let mut second = run.actor("actor-second-life", "phoenix");
    second.wait_for_log("first weights");
    // From here on only the restarted actor can finish the run.
    steady.terminate();
    steady.wait_success();
    learner.wait_success();
    second.wait_success();
    let log = second.log();
    assert!(log.contains("training_over: true"), "{log}");
    assert!(field(&log, "batches").unwrap() > 0.0, "the restarted actor published nothing");
    assert_eq!(run.train_log().len(), 60);
}

#[test]
fn the_learner_resumed_from_its_checkpoint_continues_and_actors_reconnect() {
    let run = Run::new("resume");
    let extra = ["--checkpoint-every", "5"];
    let mut learner = run.learner("learner-first", 20, &extra);
    let mut actor = run.actor("actor", "a1");
    let checkpoints = run.run_dir().join("checkpoints");
    wait_until("the first checkpoint", || checkpoints.join("match-00005").exists().then_some(()));
    learner.terminate();
    learner.wait_success();
    let stopped_at = run.train_log().len() as u64;
    assert!(stopped_at >= 5);
    let last = latest_checkpoint(&checkpoints);
    assert!(last.ends_with(format!("match-{stopped_at:05}")), "{}", last.display());
    let resumed_args = [&extra[..], &["--resume"]].concat();
    let mut resumed = run.learner("learner-resumed", 20, &resumed_args);
    resumed.wait_success();
    assert!(resumed.log().contains("resuming"));
    actor.wait_success();
    assert!(actor.log().contains("training_over: true"));
    assert_eq!(match_indices(&run.train_log()), (0..20).collect::<Vec<_>>());
}

/// The checkpoint directories on disk (not the hidden staging ones), oldest first.
fn checkpoint_dirs(checkpoints: &Path) -> Vec<PathBuf> {
    let mut dirs: Vec<PathBuf> = std::fs::read_dir(checkpoints)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.file_name().unwrap().to_string_lossy().starts_with("match-"))
        .collect();
    dirs.sort();
    dirs
}

/// The matches a checkpoint directory `match-NNNNN` holds.
fn checkpoint_matches(dir: &Path) -> u64 {
    dir.file_name().unwrap().to_string_lossy().trim_start_matches("match-").parse().unwrap()
}

/// Polls every millisecond until a checkpoint is being written (its staging directory exists).
fn caught_writing(checkpoints: &Path, deadline: std::time::Duration) -> bool {
    let started = std::time::Instant::now();
    while started.elapsed() < deadline {
        let writing = std::fs::read_dir(checkpoints).is_ok_and(|entries| {
            entries
                .filter_map(Result::ok)
                .any(|e| e.file_name().to_string_lossy().ends_with(".partial"))
        });
        if writing {
            return true;
        }
        std::thread::sleep(std::time::Duration::from_millis(1));
    }
    false
}

#[test]
fn the_learner_sigkilled_at_random_moments_resumes_losing_at_most_one_checkpoint_interval() {
    let run = Run::new("crash");
    let (matches, every) = (40u64, 4u64);
    let extra = ["--checkpoint-every", "4"];
    let resume = [&extra[..], &["--resume"]].concat();
    let checkpoints = run.run_dir().join("checkpoints");
    let mut learner = run.learner("learner-0", matches, &extra);
    let mut actors = [run.actor("actor-1", "a1"), run.actor("actor-2", "a2")];
    // The kill moments: a fixed-seed draw of how many more matches to wait for, and of a delay
    // within the match; the second crash instead waits for a checkpoint being written.
    let mut state = 0x9E37_79B9_7F4A_7C15u64;
    let mut draw = |n: u64| {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state % n
    };
    let (mut lost, mut during_write) = (Vec::new(), 0);
    for crash in 0..3 {
        let logged = run.train_log().len() as u64;
        let target = logged.max(every) + 1 + draw(5);
        wait_until("matches before the crash", || {
            (run.train_log().len() as u64 >= target).then_some(())
        });
        if crash == 1 && caught_writing(&checkpoints, std::time::Duration::from_secs(20)) {
            during_write += 1;
        } else {
            std::thread::sleep(std::time::Duration::from_millis(draw(300)));
        }
        learner.kill();
        let logged = run.train_log().len() as u64;
        let resumed_from = checkpoint_matches(checkpoint_dirs(&checkpoints).last().unwrap());
        assert!(
            resumed_from <= logged && logged - resumed_from <= every,
            "{logged} vs {resumed_from}"
        );
        lost.push(logged - resumed_from);
        learner = run.learner(&format!("learner-{}", crash + 1), matches, &resume);
        learner.wait_for_log("resuming");
    }
    learner.wait_success();
    // The actors were never restarted: they reconnected to each new learner and saw the end.
    for actor in &mut actors {
        actor.wait_success();
        assert!(actor.log().contains("training_over: true"), "{}", actor.log());
    }
    assert_eq!(match_indices(&run.train_log()), (0..matches).collect::<Vec<_>>());
    // Every checkpoint left on disk loads (the evaluator plays it), and no staging is left.
    for dir in checkpoint_dirs(&checkpoints) {
        let mut evaluator = Process::start(
            &run.dir,
            "evaluator-load",
            "tennis-evaluator",
            &["sweep", "--checkpoint", dir.to_str().unwrap(), "--matches", "2", "--skills", "0.5"],
        );
        evaluator.wait_success();
    }
    assert!(!caught_writing(&checkpoints, std::time::Duration::ZERO));
    eprintln!(
        "matches lost per crash (checkpoint every {every}): {lost:?}; kills during a checkpoint write: {during_write}"
    );
}

/// The learner's peak resident memory (VmHWM) in MiB, polled until it exits.
fn peak_rss_mib(learner: &mut Process) -> f64 {
    let status = format!("/proc/{}/status", learner.pid());
    let mut peak_kib = 0u64;
    wait_until("the learner to finish", || {
        if let Ok(text) = std::fs::read_to_string(&status) {
            let hwm = text.lines().find_map(|l| l.strip_prefix("VmHWM:"));
            if let Some(kib) = hwm.and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
            {
                peak_kib = peak_kib.max(kib);
            }
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
        learner.exited().then_some(())
    });
    peak_kib as f64 / 1024.0
}

/// A bounded run of `actors` actors (lockstep 4) on one learner: every actor served to the end,
/// nothing rejected; returns the learner's peak resident memory in MiB.
fn served_run(test: &str, actors: usize, matches: u64) -> f64 {
    let run = Run::new(test);
    // The actors first, all waiting for weights, so that none joins after the run is over.
    let mut processes: Vec<Process> = (0..actors)
        .map(|i| {
            let id = format!("a{i}");
            let args = run.actor_args(&id, &run.endpoint);
            let args: Vec<&str> = args.iter().map(String::as_str).collect();
            Process::start(&run.dir, &format!("actor-{i}"), "tennis-actor", &args)
        })
        .collect();
    for actor in &processes {
        actor.wait_for_log("waiting for the learner's weights");
    }
    let (mut learner, observer) = run.observed_learner(matches);
    let status = observer.learner_status(|s| s.actors_seen as usize == actors);
    assert!(status.rejected.is_empty(), "{:?}", status.rejected);
    let peak = peak_rss_mib(&mut learner);
    learner.wait_success();
    let log = learner.log();
    assert!(!log.contains("rejected={\"") && !log.contains("rejected message"), "{log}");
    for actor in &mut processes {
        actor.wait_success();
        let log = actor.log();
        assert!(log.contains("training_over: true"), "{log}");
        assert!(field(&log, "batches").unwrap() > 0.0, "an actor never published: {log}");
    }
    assert_eq!(match_indices(&run.train_log()), (0..matches).collect::<Vec<_>>());
    peak
}

#[test]
fn sixteen_actors_on_one_learner_are_all_served_with_bounded_memory() {
    let with_two = served_run("load-2", 2, 160);
    let with_sixteen = served_run("load-16", 16, 160);
    eprintln!("learner peak RSS: {with_two:.0} MiB with 2 actors, {with_sixteen:.0} MiB with 16");
    // The replay buffer and the networks are the same size whatever the number of actors; what
    // grows is per-actor bookkeeping and Zenoh's transport state.
    assert!(with_sixteen < 1.5 * with_two, "{with_sixteen:.0} MiB against {with_two:.0} MiB");
}

fn latest_checkpoint(checkpoints: &Path) -> PathBuf {
    std::fs::read_dir(checkpoints).unwrap().map(|e| e.unwrap().path()).max().unwrap()
}

#[test]
fn foreign_corrupt_and_non_finite_messages_are_rejected_and_counted_while_training_goes_on() {
    let run = Run::new("reject");
    let (mut learner, observer) = run.observed_learner(12);
    let key = observer.keys().transitions("intruder").unwrap();
    let mut foreign = TransitionBatch::first_serves(&run.run_id, "intruder", 8);
    foreign.header = Header::new("another-run");
    let mut poisoned = TransitionBatch::first_serves(&run.run_id, "intruder", 8);
    poisoned.rewards.0[3] = f32::NAN;
    let status = wait_until("every rejection counted", || {
        observer.put_bytes(&key, b"\x93\xc1 not a message".to_vec());
        observer.put(&key, &Message::Transitions(foreign.clone()));
        observer.put(&key, &Message::Transitions(poisoned.clone()));
        std::thread::sleep(std::time::Duration::from_millis(200));
        let status = observer.learner_status(|_| true);
        let counted = ["undecodable", "foreign_run", "non_finite"]
            .iter()
            .all(|reason| status.rejected.get(*reason).is_some_and(|&n| n >= 1));
        counted.then_some(status)
    });
    println!("rejected: {:?}", status.rejected);
    let mut actor = run.actor("actor", "a1");
    learner.wait_success();
    actor.wait_success();
    assert_eq!(run.train_log().len(), 12, "training went on");
    assert!(learner.log().contains("rejected a message"));
}

/// Runs `ip` with arguments; true when it succeeded.
fn ip(args: &[&str]) -> bool {
    Command::new("ip").args(args).status().is_ok_and(|s| s.success())
}

/// A network namespace joined to this one by a veth pair; removed when dropped.
struct Namespace {
    name: String,
    host_link: String,
}

impl Namespace {
    const HOST_ADDRESS: &'static str = "10.213.0.1";

    fn create() -> Option<Namespace> {
        let root = Command::new("id").arg("-u").output().ok()?;
        if String::from_utf8_lossy(&root.stdout).trim() != "0" {
            return None;
        }
        let id = std::process::id() % 100_000;
        let ns = Namespace { name: format!("tennis-e2e-{id}"), host_link: format!("te{id}h") };
        let peer = format!("te{id}n");
        let steps: [&[&str]; 8] = [
            &["netns", "add", &ns.name],
            &["link", "add", &ns.host_link, "type", "veth", "peer", "name", &peer],
            &["link", "set", &peer, "netns", &ns.name],
            &["addr", "add", &format!("{}/30", Namespace::HOST_ADDRESS), "dev", &ns.host_link],
            &["link", "set", &ns.host_link, "up"],
            &["-n", &ns.name, "addr", "add", "10.213.0.2/30", "dev", &peer],
            &["-n", &ns.name, "link", "set", &peer, "up"],
            &["-n", &ns.name, "link", "set", "lo", "up"],
        ];
        steps.iter().all(|args| ip(args)).then_some(ns)
    }
}

impl Drop for Namespace {
    fn drop(&mut self) {
        ip(&["link", "del", &self.host_link]);
        ip(&["netns", "del", &self.name]);
    }
}

#[test]
fn an_actor_in_another_network_namespace_feeds_the_learner_across_a_veth_pair() {
    let Some(namespace) = Namespace::create() else {
        println!("skipped: creating a network namespace and a veth pair needs root (and `ip`)");
        return;
    };
    let mut run = Run::new("netns");
    let port = run.endpoint.rsplit(':').next().unwrap().to_string();
    run.endpoint = format!("tcp/{}:{port}", Namespace::HOST_ADDRESS);
    let mut learner = run.learner("learner", 8, &[]);
    learner.wait_for_log("serving");
    let args = run.actor_args("remote", &run.endpoint);
    let actor_binary = binary("tennis-actor");
    let mut actor = Process::start_with(
        &run.dir,
        "actor-in-namespace",
        Command::new("ip").args(["netns", "exec", &namespace.name]).arg(&actor_binary).args(&args),
    );
    learner.wait_success();
    actor.wait_success();
    assert!(actor.log().contains("training_over: true"), "{}", actor.log());
    assert_eq!(run.train_log().len(), 8);
}
