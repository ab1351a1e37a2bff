//! The single-process trainer end to end on small budgets: reproducible by seed, resumable from a
//! checkpoint as if never interrupted, and refusing a checkpoint made with other settings.

use std::path::{Path, PathBuf};
use tennis_learner::{Curriculum, Learner, LocalRun, MatchRecord, RunFiles, TrainConfig};

const CHECKPOINT_EVERY: u64 = 3;

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("tennis-learner-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn small(matches: u64) -> TrainConfig {
    TrainConfig {
        matches,
        max_steps: 60,
        curriculum: Curriculum::FivePhase,
        ..TrainConfig::default()
    }
}

fn run(directory: &Path, config: TrainConfig) -> Vec<MatchRecord> {
    let learner = Learner::create(directory, "test", config, CHECKPOINT_EVERY).unwrap();
    LocalRun::new(learner).unwrap().train().unwrap();
    read_log(directory)
}

fn read_log(directory: &Path) -> Vec<MatchRecord> {
    std::fs::read_to_string(directory.join("train.jsonl"))
        .unwrap()
        .lines()
        .map(|line| serde_json::from_str(line).unwrap())
        .collect()
}

/// The record without its wall-clock fields.
fn deterministic(mut record: MatchRecord) -> MatchRecord {
    record.steps_per_second = 0.0;
    record.wall_seconds = 0.0;
    record
}

#[test]
fn the_same_seed_gives_the_same_training_log() {
    let root = scratch("seed");
    let first = run(&root.join("a"), small(50));
    let second = run(&root.join("b"), small(50));
    assert_eq!(first.len(), 50);
    assert!(first.iter().any(|r| r.mean_loss.is_some()), "training happened");
    let strip = |log: Vec<MatchRecord>| log.into_iter().map(deterministic).collect::<Vec<_>>();
    assert_eq!(strip(first.clone()), strip(second));
    let other = run(&root.join("c"), TrainConfig { seed: 1, ..small(50) });
    assert_ne!(strip(first), strip(other), "another seed, another run");
    std::fs::remove_dir_all(&root).unwrap();
}

#[test]
fn a_resumed_run_continues_exactly() {
    let root = scratch("resume");
    let whole = run(&root.join("whole"), small(9));
    let split = root.join("split");
    run(&split, small(4)); // checkpoints at 3 and 4; the 4th match will be replayed from match 3
    let checkpoint = split.join("checkpoints").join("match-00003");
    std::fs::remove_dir_all(split.join("checkpoints").join("match-00004")).unwrap();
    assert_eq!(RunFiles::latest_checkpoint(&split), Some(checkpoint.clone()));
    let learner = Learner::resume(&split, "test", small(9), CHECKPOINT_EVERY).unwrap();
    assert_eq!(learner.matches(), 3);
    LocalRun::new(learner).unwrap().train().unwrap();
    let resumed = read_log(&split);
    assert_eq!(resumed.len(), 9, "the log keeps matches 0-2 and continues from 3");
    let strip = |log: Vec<MatchRecord>| log.into_iter().map(deterministic).collect::<Vec<_>>();
    assert_eq!(strip(resumed), strip(whole));
    std::fs::remove_dir_all(&root).unwrap();
}

#[test]
fn a_checkpoint_from_other_settings_is_refused() {
    let root = scratch("mismatch");
    run(&root, small(3));
    let checkpoint = RunFiles::latest_checkpoint(&root).unwrap();
    assert!(checkpoint.ends_with("match-00003"));
    let other = TrainConfig { updates_per_transition: 0.5, ..small(6) };
    let message =
        Learner::resume(&root, "test", other, CHECKPOINT_EVERY).err().unwrap().to_string();
    assert!(message.contains("another configuration"), "{message}");
    assert!(
        Learner::create(&root, "test", small(3), CHECKPOINT_EVERY).is_err(),
        "a new run never overwrites an old one"
    );
    std::fs::remove_dir_all(&root).unwrap();
}
