//! Load: many actor processes on one learner, every one served, nothing rejected, the learner's
//! memory bounded. Its own test binary, so that its 18 processes do not starve other tests.

use tennis_e2e::*;

/// The learner's peak resident memory (VmHWM) in MiB, polled until it exits.
fn peak_rss_mib(learner: &mut Process) -> f64 {
    let mut peak = 0f64;
    wait_until("the learner to finish", || {
        if let Some((_, hwm)) = resident_mib(learner.pid()) {
            peak = peak.max(hwm);
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
        learner.exited().then_some(())
    });
    peak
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
