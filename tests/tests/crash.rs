//! The learner killed without warning (SIGKILL) at random moments of one distributed run, one of
//! them while a checkpoint is being written, and resumed each time: the run finishes with every
//! match logged once, every checkpoint loads, the actors are never restarted, and the work lost
//! per crash is at most one checkpoint interval. Its own test binary, so that no other test
//! competes with it for the two cores.

use std::path::{Path, PathBuf};
use tennis_e2e::*;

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
    let (matches, every) = (60u64, 4u64);
    let extra = ["--checkpoint-every", "4"];
    let resume = [&extra[..], &["--resume"]].concat();
    let checkpoints = run.run_dir().join("checkpoints");
    let mut learner = run.learner("learner-0", matches, &extra);
    let mut actors = [run.actor("actor-1", "a1"), run.actor("actor-2", "a2")];
    // The kill moments: a fixed-seed draw of how many more matches to wait for, and of a delay
    // within the match; the second crash instead waits for a checkpoint being written. A target
    // stays inside the run: a resumed learner takes at once what its actors played meanwhile (a
    // burst of 10-16 matches), so a target past the end would never be logged.
    let mut state = 0x9E37_79B9_7F4A_7C15u64;
    let mut draw = |n: u64| {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state % n
    };
    let (mut lost, mut during_write, mut mid_run) = (Vec::new(), 0, 0);
    for crash in 0..3 {
        let logged = run.train_log().len() as u64;
        let target = (logged.max(every) + 1 + draw(5)).min(matches - 1);
        wait_until("matches before the crash", || {
            (run.train_log().len() as u64 >= target).then_some(())
        });
        if crash == 1 && caught_writing(&checkpoints, std::time::Duration::from_secs(20)) {
            during_write += 1;
        } else {
            std::thread::sleep(std::time::Duration::from_millis(draw(300)));
        }
        mid_run += usize::from(!learner.exited());
        learner.kill();
        let logged = run.train_log().len() as u64;
        // The run resumes from the newest checkpoint with the training state (with buffers this
        // small, every checkpoint takes it; `tennis_dqn::checkpoint::STATE_FILE`).
        let resumable = checkpoint_dirs(&checkpoints)
            .into_iter()
            .rev()
            .find(|c| c.join("optimizer.safetensors.zst").is_file());
        let resumed_from = checkpoint_matches(&resumable.unwrap());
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
        "matches lost per crash (checkpoint every {every}): {lost:?}; kills during a checkpoint write: {during_write}; kills of a running learner: {mid_run} of 3"
    );
}
