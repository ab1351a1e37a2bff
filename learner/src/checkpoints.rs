//! What a run keeps of its checkpoints (`Keeping`): one every so many matches, the newest
//! `RECENT` whatever their spacing, and the training state (what resuming needs, most of a
//! checkpoint's bytes) in the newest few only. A 54,000-match strategy run keeps about 200 MB
//! with the defaults, where every checkpoint and two uncompressed training states took 1.7 GB.

use std::path::{Path, PathBuf};
use tennis_dqn::checkpoint;
use tennis_runlog::RunDirectory;

/// Checkpoints kept whatever their spacing, the newest first.
pub const RECENT: usize = 10;

/// How often a run writes a checkpoint and which ones it keeps.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Keeping {
    /// A checkpoint every this many matches (and at the end).
    pub every: u64,
    /// Older than the newest `RECENT`, a checkpoint stays only where its matches are a multiple
    /// of this (0: every checkpoint stays).
    pub spacing: u64,
    /// Checkpoints that keep the training state, the newest first (at least 1).
    pub training_states: usize,
}

impl Keeping {
    /// A checkpoint every `every` matches, all of them kept, the newest two resumable.
    pub fn every(every: u64) -> Keeping {
        Keeping { every, spacing: 0, training_states: 2 }
    }

    /// Drops what the run no longer keeps in `directory`: the training state of all but the
    /// newest `training_states` checkpoints holding one, then the checkpoints off the spacing
    /// older than the newest `RECENT` (never one holding the training state, nor `writing`, the
    /// one whose training state is being written).
    pub fn prune(
        &self,
        directory: &Path,
        writing: Option<&Path>,
    ) -> Result<(), checkpoint::CheckpointError> {
        let all = RunDirectory::new(directory).all_checkpoints();
        let resumable: Vec<&PathBuf> =
            all.iter().filter(|c| checkpoint::has_training_state(c)).collect();
        for older in resumable.iter().rev().skip(self.training_states) {
            checkpoint::drop_training_state(older)?;
        }
        if self.spacing == 0 {
            return Ok(());
        }
        for older in all.iter().rev().skip(RECENT) {
            let on_spacing = RunDirectory::matches_of(older).is_some_and(|m| m % self.spacing == 0);
            let kept = on_spacing || checkpoint::has_training_state(older);
            if !kept && writing != Some(older.as_path()) {
                std::fs::remove_dir_all(older).map_err(|source| {
                    checkpoint::CheckpointError::Io { path: older.clone(), source }
                })?;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn older_checkpoints_off_the_spacing_and_older_training_states_go() {
        let root = std::env::temp_dir().join(format!("keeping-{}", std::process::id()));
        let run = RunDirectory::new(&root);
        for matches in (100..=3000).step_by(100) {
            let directory = run.checkpoint(matches);
            std::fs::create_dir_all(&directory).unwrap();
            std::fs::write(directory.join(checkpoint::STATE_FILE), b"state").unwrap();
        }
        // The state of 1500 is being written: the directory stays.
        std::fs::remove_file(run.checkpoint(1500).join(checkpoint::STATE_FILE)).unwrap();
        let writing = run.checkpoint(1500);
        Keeping { every: 100, spacing: 1000, training_states: 1 }
            .prune(&root, Some(&writing))
            .unwrap();
        let kept: Vec<u64> =
            run.all_checkpoints().iter().map(|c| RunDirectory::matches_of(c).unwrap()).collect();
        let mut expected = vec![1000, 1500, 2000];
        expected.extend((2100..=3000).step_by(100));
        assert_eq!(kept, expected);
        let resumable: Vec<u64> = (run.all_checkpoints().iter())
            .filter(|c| checkpoint::has_training_state(c))
            .map(|c| RunDirectory::matches_of(c).unwrap())
            .collect();
        assert_eq!(resumable, vec![3000]);
        std::fs::remove_dir_all(&root).unwrap();
    }
}
