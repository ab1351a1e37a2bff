//! The learner's checkpoints as they are written (`Checkpoints`): what a run keeps of them
//! (`Keeping`: one every so many matches, the newest `RECENT` whatever their spacing, and the
//! training state, what resuming needs and most of a checkpoint's bytes, in the newest few
//! only), when the training state is due again (`StatePacing`), and the one being written on a
//! thread of its own (`StateWrite`). A 54,000-match strategy run keeps about 200 MB with the
//! defaults, where every checkpoint and two uncompressed training states took 1.7 GB. What a
//! checkpoint holds is the learner's (`Learner::checkpoint`).

use crate::replay::ReplayBuffer;
use std::path::{Path, PathBuf};
use std::time::Instant;
use tennis_dqn::checkpoint;
use tennis_runlog::RunDirectory;

/// A checkpoint holds the training state (what resuming needs: Adam's moments and the replay
/// buffer, seconds to write at millions of transitions) only where writing it costs at most this
/// share of the time since the last one that did, or took under `QUICK_STATE_WRITE` seconds; the
/// run's last checkpoint always holds it. A state that took longer is written on a thread of its
/// own while training goes on (the learner pays only for a copy).
const STATE_WRITE_SHARE: f64 = 0.1;
const QUICK_STATE_WRITE: f64 = 0.05;

/// When the training state is due again: the last write's end and length bound its share of time.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct StatePacing {
    /// When the last write ended, and how long it took (seconds).
    last: Option<(Instant, f64)>,
}

impl StatePacing {
    fn due(&self, now: Instant) -> bool {
        self.last.is_none_or(|(ended, seconds)| {
            seconds < QUICK_STATE_WRITE
                || STATE_WRITE_SHARE * (now.duration_since(ended).as_secs_f64() + seconds)
                    >= seconds
        })
    }

    pub(crate) fn written(&mut self, started: Instant, ended: Instant) {
        self.last = Some((ended, ended.duration_since(started).as_secs_f64()));
    }

    /// Whether the last write took long enough to go on a thread of its own.
    fn slow(&self) -> bool {
        self.last.is_some_and(|(_, seconds)| seconds >= QUICK_STATE_WRITE)
    }
}

/// The training state being added to a saved checkpoint on a thread of its own; the thread
/// returns when it finished.
pub(crate) struct StateWrite {
    started: Instant,
    /// The checkpoint it is written into.
    directory: PathBuf,
    thread: std::thread::JoinHandle<Result<Instant, checkpoint::CheckpointError>>,
}

/// How the next checkpoint is written.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Write {
    /// The networks and the progress only.
    NetworksOnly,
    /// With the training state, written before training goes on.
    WithState,
    /// The networks and the progress now, the training state on a thread of its own from copies
    /// (`Checkpoints::write_state_beside`).
    StateOnThread,
}

/// The run's checkpoints: what it keeps, when the training state is due, the one being written.
pub struct Checkpoints {
    pub keeping: Keeping,
    pub(crate) pacing: StatePacing,
    pub(crate) writing: Option<StateWrite>,
    /// The (matches, updates) of the last checkpoint saved or resumed from, and whether it holds
    /// the training state.
    last: Option<(u64, u64, bool)>,
}

impl Checkpoints {
    pub fn new(keeping: Keeping) -> Checkpoints {
        Checkpoints { keeping, pacing: StatePacing::default(), writing: None, last: None }
    }

    /// The run resumed from its checkpoint at `matches` and `updates`, which holds the state.
    pub fn resumed(&mut self, matches: u64, updates: u64) {
        self.last = Some((matches, updates, true));
    }

    /// Whether the last checkpoint is the one at `matches` and `updates`, with the state.
    pub fn holds_state_at(&self, matches: u64, updates: u64) -> bool {
        self.last == Some((matches, updates, true))
    }

    /// How the next checkpoint is to be written, and when it began: with the training state
    /// where `last` or due (none being written then), on a thread of its own where the last
    /// state's write was slow (but the run's last). A state written on a thread is collected
    /// first where it finished (waited for, where `last`).
    pub fn plan(&mut self, run: &Path, last: bool) -> anyhow::Result<(Write, Instant)> {
        self.finish_write(run, last)?;
        let started = Instant::now();
        let with_state = last || (self.writing.is_none() && self.pacing.due(started));
        let write = match (with_state, !last && self.pacing.slow()) {
            (false, _) => Write::NetworksOnly,
            (true, false) => Write::WithState,
            (true, true) => Write::StateOnThread,
        };
        Ok((write, started))
    }

    /// Writes the training state of the checkpoint in `directory` (saved already without it) on
    /// a thread of its own, from copies of the networks' part and the replay buffer.
    pub fn write_state_beside(
        &mut self,
        started: Instant,
        directory: PathBuf,
        networks: Vec<(String, tch::Tensor)>,
        replay: ReplayBuffer,
    ) {
        let into = directory.clone();
        let thread = std::thread::spawn(move || {
            let mut state = networks;
            state.extend(replay.to_tensors());
            checkpoint::save_state(&into, &state).map(|()| Instant::now())
        });
        self.writing = Some(StateWrite { started, directory, thread });
    }

    /// The checkpoint at `at` (matches, updates) of the run in `run` saved as `write` began at
    /// `started`: the pacing follows a state written, and what the run no longer keeps goes.
    pub fn saved(
        &mut self,
        run: &Path,
        at: (u64, u64),
        write: Write,
        started: Instant,
    ) -> anyhow::Result<()> {
        if write == Write::WithState {
            self.pacing.written(started, Instant::now());
        }
        self.last = Some((at.0, at.1, write != Write::NetworksOnly));
        self.prune(run)
    }

    /// Collects the training state's write where it finished, or waits for it where `wait`.
    pub fn finish_write(&mut self, run: &Path, wait: bool) -> anyhow::Result<()> {
        if let Some(write) = self.writing.take_if(|w| wait || w.thread.is_finished()) {
            let ended = write
                .thread
                .join()
                .map_err(|_| anyhow::anyhow!("the training state's writer panicked"))??;
            self.pacing.written(write.started, ended);
            self.prune(run)?;
        }
        Ok(())
    }

    fn prune(&self, run: &Path) -> anyhow::Result<()> {
        let writing = self.writing.as_ref().map(|w| w.directory.as_path());
        Ok(self.keeping.prune(run, writing)?)
    }
}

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
    use std::time::Duration;

    #[test]
    fn the_training_state_takes_at_most_its_share_of_the_time() {
        let mut pacing = StatePacing::default();
        let start = Instant::now();
        assert!(pacing.due(start), "the first checkpoint holds it");
        let at = |seconds: f64| start + Duration::from_secs_f64(seconds);
        pacing.written(start, at(2.0)); // a two-second write
        assert!(!pacing.due(at(2.0)));
        assert!(!pacing.due(at(19.9)), "2 s of the 19.9 s since it began is over a tenth");
        assert!(pacing.due(at(20.0)), "2 s of 20 s is a tenth");
        pacing.written(at(30.0), at(30.001)); // a small buffer: always due
        assert!(pacing.due(at(30.001)));
    }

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
