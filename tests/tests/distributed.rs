//! The distributed system end to end: real learner, actor and evaluator processes with real Zenoh
//! sessions on 127.0.0.1 (one test also across a veth pair into a network namespace), on small
//! budgets (short matches, few of them). Every wait has a deadline and every process is stopped
//! by its pid, so each test ends by itself.

use std::path::{Path, PathBuf};
use tennis_e2e::*;
use tennis_protocol::{encode, Header, Message, TransitionBatch};

#[test]
fn weights_flow_to_two_actors_and_the_evaluator_and_the_rate_limiter_holds() {
    let run = Run::new("flow");
    let mut evaluator = run.evaluator(&["--connect", &run.endpoint], 500);
    // The actors first, both waiting for weights: the run is short enough for one actor alone to
    // play all of it before a second one has started.
    let mut actors = [run.actor("actor-1", "a1"), run.actor("actor-2", "a2")];
    for actor in &actors {
        actor.wait_for_log("waiting for the learner's weights");
    }
    let (mut learner, _observer) = run.observed_learner(48);
    learner.wait_success();
    // Both actors fed it, and nothing was rejected (its status lines say so: the run is over too
    // quickly now to count on an observer catching a given status).
    let statuses: Vec<String> =
        learner.log().lines().filter(|l| l.contains("status matches")).map(String::from).collect();
    let seen = statuses.iter().filter_map(|l| field(l, "actors_seen")).fold(0.0, f64::max);
    assert_eq!(seen, 2.0, "{statuses:?}");
    assert!(statuses.iter().all(|l| l.contains("rejected={}")), "{statuses:?}");
    for actor in &mut actors {
        actor.wait_success();
        let log = actor.log();
        assert!(log.contains("training_over: true"), "{} did not see the end:\n{log}", actor.name);
        let applied = field(&log, "snapshots_applied").unwrap();
        assert!(applied > 1.0, "{} applied {applied} snapshots", actor.name);
        assert!(field(&log, "batches").unwrap() > 0.0);
    }
    assert_eq!(match_indices(&run.train_log()), (0..48).collect::<Vec<_>>());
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
    for row in ["| random | 0.50 |", "| point-optimum | 0.50 |", "(the final weights)"] {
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
    // A valid batch with one bit changed on the way: its checksum fails.
    let mut damaged =
        encode(&Message::Transitions(TransitionBatch::first_serves(&run.run_id, "intruder", 8)));
    let last = damaged.len() - 1;
    damaged[last] ^= 1;
    let status = wait_until("every rejection counted", || {
        observer.put_bytes(&key, b"\x93\xc1 not a message".to_vec());
        observer.put_bytes(&key, damaged.clone());
        observer.put(&key, &Message::Transitions(foreign.clone()));
        observer.put(&key, &Message::Transitions(poisoned.clone()));
        std::thread::sleep(std::time::Duration::from_millis(200));
        let status = observer.learner_status(|_| true);
        let counted = ["corrupt", "foreign_run", "non_finite"]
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

#[test]
fn an_actor_in_another_network_namespace_feeds_the_learner_across_a_veth_pair() {
    let Some(namespace) = Namespace::create(0) else {
        println!("skipped: creating a network namespace and a veth pair needs root (and `ip`)");
        return;
    };
    let mut run = Run::new("netns");
    let port = run.endpoint.rsplit(':').next().unwrap().to_string();
    run.endpoint = format!("tcp/{}:{port}", namespace.host_address);
    let mut learner = run.learner("learner", 8, &[]);
    learner.wait_for_log("serving");
    let args = run.actor_args("remote", &run.endpoint);
    let actor_binary = binary("tennis-actor");
    let mut actor = Process::start_with(
        &run.dir,
        "actor-in-namespace",
        namespace.exec(&actor_binary).args(&args),
    );
    learner.wait_success();
    actor.wait_success();
    assert!(actor.log().contains("training_over: true"), "{}", actor.log());
    assert_eq!(run.train_log().len(), 8);
}

#[test]
fn a_self_playing_run_publishes_its_league_and_a_late_actor_fetches_it_by_query() {
    let run = Run::new("league");
    // The paper's one update per transition: a member every 100 updates comes soon.
    let league = [
        "--league",
        "0.8",
        "--opponent-mix",
        "baseliner,net-rusher",
        "--league-every",
        "100",
        "--league-size",
        "3",
        "--curriculum",
        "fixed:0.5",
    ];
    let mut learner = run.learner("learner", 60, &league);
    learner.wait_for_log("serving");
    let mut evaluator = run.evaluator(&["--connect", &run.endpoint], 2000);
    let mut first = run.actor("actor-1", "a1");
    let members = learner.wait_for_log("league member");
    assert!(members.contains("league member"));
    // Three members published before the second actor starts: it gets the newest three by query.
    wait_until("three league members", || {
        (learner.log().matches("league member").count() >= 3).then_some(())
    });
    let mut late = run.actor("actor-2", "a2");
    learner.wait_success();
    for actor in [&mut first, &mut late] {
        actor.wait_success();
        let log = actor.log();
        let joined = field(&log, "league_members").unwrap();
        assert!(joined >= 3.0, "{} took {joined} league members:\n{log}", actor.name);
    }
    let published = learner.log().matches("league member").count() as f64;
    assert!(field(&first.log(), "league_members").unwrap() <= published);
    assert_eq!(match_indices(&run.train_log()), (0..60).collect::<Vec<_>>());
    // The evaluator gives every snapshot it swept its exact standing against playing opponents.
    evaluator.wait_success();
    let evaluations = lines(&run.run_dir().join("eval.jsonl"));
    assert!(!evaluations.is_empty());
    for line in &evaluations {
        let record: serde_json::Value = serde_json::from_str(line).unwrap();
        let exploitability = record["standing"]["exploitability"].as_f64().unwrap();
        assert!((0.0..0.5).contains(&exploitability), "{line}");
        assert_eq!(record["standing"]["against_styles"].as_object().unwrap().len(), 4);
    }
    let report = std::fs::read_to_string(run.run_dir().join("eval-report.md")).unwrap();
    assert!(report.contains("Against playing opponents, exactly, by snapshot"), "{report}");
    assert!(report.contains("| exploitability | baseliner |"), "{report}");
    let page = std::fs::read_to_string(run.run_dir().join("report.html")).unwrap();
    assert!(page.contains("id=\"standings\""), "the standings figure on the report page");
    // `report` adds the newest checkpoint against each style, beside the exact values, and its
    // exact strategy map against one.
    let output = std::process::Command::new(binary("tennis-evaluator"))
        .args(["report", "--matches", "20", "--map-opponent", "baseliner"])
        .arg(run.run_dir())
        .output()
        .unwrap();
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    let report = std::fs::read_to_string(run.run_dir().join("eval-report.md")).unwrap();
    assert!(report.contains("against each style at skill 0.50"), "{report}");
    for style in ["baseliner", "net-rusher", "counterpuncher", "big-server"] {
        assert!(report.contains(&format!("| {style} | ")), "{style}: {report}");
    }
    let page = std::fs::read_to_string(run.run_dir().join("report.html")).unwrap();
    assert!(page.contains("id=\"strategy_map_against_style\""), "the map against a style");
}
