//! The one owner of a run's files: every path under `runs/<run-id>/` is named here, and nowhere
//! else.
//!
//! | file | written by | what |
//! |---|---|---|
//! | `config.json` | the learner | the training configuration |
//! | `train.jsonl` | the learner | one `MatchRecord` per match |
//! | `tensorboard/` | the learner | its TensorBoard scalars |
//! | `checkpoints/match-NNNNN/` | the learner | checkpoints (the files inside: `tennis_dqn::checkpoint`) |
//! | `eval.jsonl` | the evaluator | one record per snapshot and skill |
//! | `eval-tensorboard/` | the evaluator | its TensorBoard scalars |
//! | `eval-report.md`, `report.html` | the evaluator | the run's reports |
//! | `logs/` | `launch/local.sh` | each process's log |

use std::path::{Path, PathBuf};

/// A run's directory.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RunDirectory {
    root: PathBuf,
}

const CHECKPOINT_PREFIX: &str = "match-";

impl RunDirectory {
    pub fn new(root: impl Into<PathBuf>) -> RunDirectory {
        RunDirectory { root: root.into() }
    }

    /// `runs_dir/run_id`.
    pub fn of_run(runs_dir: &Path, run_id: &str) -> RunDirectory {
        RunDirectory::new(runs_dir.join(run_id))
    }

    pub fn root(&self) -> &Path {
        &self.root
    }

    /// The run's name: its directory's.
    pub fn name(&self) -> String {
        self.root.file_name().map_or_else(
            || self.root.display().to_string(),
            |name| name.to_string_lossy().into_owned(),
        )
    }

    pub fn config(&self) -> PathBuf {
        self.root.join("config.json")
    }

    pub fn train_log(&self) -> PathBuf {
        self.root.join("train.jsonl")
    }

    pub fn tensorboard(&self) -> PathBuf {
        self.root.join("tensorboard")
    }

    pub fn checkpoints(&self) -> PathBuf {
        self.root.join("checkpoints")
    }

    /// The checkpoint made after `matches` matches.
    pub fn checkpoint(&self, matches: u64) -> PathBuf {
        self.checkpoints().join(format!("{CHECKPOINT_PREFIX}{matches:05}"))
    }

    /// Every checkpoint, the fewest matches first by number, not by name (`match-99750` comes
    /// before `match-130000`: the names are padded to five digits only); none if there is no
    /// checkpoint directory.
    pub fn all_checkpoints(&self) -> Vec<PathBuf> {
        let Ok(entries) = std::fs::read_dir(self.checkpoints()) else { return Vec::new() };
        let mut found: Vec<PathBuf> = entries
            .filter_map(Result::ok)
            .filter(|e| e.file_name().to_string_lossy().starts_with(CHECKPOINT_PREFIX))
            .filter(|e| e.path().is_dir())
            .map(|e| e.path())
            .collect();
        found.sort_by_key(|c| (RunDirectory::matches_of(c), c.clone()));
        found
    }

    /// The matches a checkpoint directory of a run was made after (`match-NNNNN`).
    pub fn matches_of(checkpoint: &Path) -> Option<u64> {
        checkpoint.file_name()?.to_str()?.strip_prefix(CHECKPOINT_PREFIX)?.parse().ok()
    }

    /// The checkpoint with the most matches, if any.
    pub fn latest_checkpoint(&self) -> Option<PathBuf> {
        self.all_checkpoints().pop()
    }

    pub fn eval_log(&self) -> PathBuf {
        self.root.join("eval.jsonl")
    }

    pub fn eval_tensorboard(&self) -> PathBuf {
        self.root.join("eval-tensorboard")
    }

    pub fn eval_report(&self) -> PathBuf {
        self.root.join("eval-report.md")
    }

    pub fn report_page(&self) -> PathBuf {
        self.root.join("report.html")
    }

    pub fn logs(&self) -> PathBuf {
        self.root.join("logs")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_latest_checkpoint_has_the_most_matches() {
        let root = std::env::temp_dir().join(format!("runlog-dir-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        let run = RunDirectory::of_run(&root, "run-1");
        assert_eq!(run.name(), "run-1");
        assert_eq!(run.latest_checkpoint(), None);
        for matches in [5, 40, 100] {
            std::fs::create_dir_all(run.checkpoint(matches)).unwrap();
        }
        std::fs::create_dir_all(run.checkpoints().join(".staging-match-00200")).unwrap();
        assert_eq!(run.latest_checkpoint(), Some(run.checkpoint(100)));
        assert!(run.checkpoint(100).ends_with("checkpoints/match-00100"));
        // Past five digits the names no longer sort as the numbers do.
        for matches in [99_750, 130_000] {
            std::fs::create_dir_all(run.checkpoint(matches)).unwrap();
        }
        assert_eq!(run.latest_checkpoint(), Some(run.checkpoint(130_000)));
        let order: Vec<u64> =
            run.all_checkpoints().iter().map(|c| RunDirectory::matches_of(c).unwrap()).collect();
        assert_eq!(order, [5, 40, 100, 99_750, 130_000]);
        std::fs::remove_dir_all(&root).unwrap();
    }
}
