//! The single-process trainer end to end on small budgets: reproducible by seed, resumable from a
//! checkpoint as if never interrupted, and refusing a checkpoint made with other settings.

use std::path::{Path, PathBuf};
use tennis_learner::{train, Curriculum, LocalTrainer, MatchRecord, RunFiles, TrainConfig};

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("tennis-learner-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn small(matches: u64) -> TrainConfig {
    TrainConfig {
        matches,
        max_steps: 60,
        checkpoint_every: 3,
        curriculum: Curriculum::FivePhase,
        ..TrainConfig::default()
    }
}

fn run(directory: &Path, config: TrainConfig) -> Vec<MatchRecord> {
    let mut files = RunFiles::open(directory, &config, None).unwrap();
    let mut local = LocalTrainer::new("test", config).unwrap();
    train(&mut local, &mut files).unwrap();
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
    let mut local = LocalTrainer::resume("test", small(9), &checkpoint).unwrap();
    assert_eq!(local.matches(), 3);
    let mut files = RunFiles::open(&split, &small(9), Some(local.matches())).unwrap();
    train(&mut local, &mut files).unwrap();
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
    let other = TrainConfig { replay_ratio: 0.5, ..small(6) };
    let message = LocalTrainer::resume("test", other, &checkpoint).err().unwrap().to_string();
    assert!(message.contains("another configuration"), "{message}");
    assert!(
        RunFiles::open(&root, &small(3), None).is_err(),
        "a new run never overwrites an old one"
    );
    std::fs::remove_dir_all(&root).unwrap();
}
