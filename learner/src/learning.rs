//! The learner's state, shared by both modes (`local` and `run`): the online and target networks
//! and their optimiser, the replay buffer, the gradient steps owed per transition taken in, the
//! global match count that drives the curriculum, epsilon and target schedules, and the run's
//! files. It is the one place where a finished match becomes its log line, its TensorBoard
//! scalars and, when due, a checkpoint that saves and restores all of the above.

use crate::config::{TargetSync, TrainConfig};
use crate::n_step::NStep;
use crate::replay::ReplayBuffer;
use crate::run_files::RunFiles;
use anyhow::Context;
use rand::Rng;
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;
use std::path::{Path, PathBuf};
use std::time::Instant;
use tch::Tensor;
use tennis_dqn::checkpoint::{self, CheckpointContents};
use tennis_dqn::{Compute, HostBatch, Trainer};
use tennis_protocol::TransitionBatch;
use tennis_runlog::{MatchRecord, RunDirectory};
use tennis_sim::{MatchStats, Stream};

const WIN_RATE_WINDOW: usize = 100;
/// Checkpoints that keep the training state, the newest first.
const RESUMABLE_CHECKPOINTS: usize = 2;

/// What a checkpoint records besides tensors.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Progress {
    pub run_id: String,
    pub config: TrainConfig,
    pub matches: u64,
    pub updates: u64,
    /// Transitions inserted into the replay buffer.
    pub global_steps: u64,
    /// Gradient steps owed (fractional).
    pub updates_owed: f64,
    pub epsilon: f64,
    pub curriculum_phase: usize,
    pub skill: f64,
    pub recent_wins: Vec<bool>,
    pub wall_seconds: f64,
}

/// How a match that an actor finished is reported to the learner.
#[derive(Clone, Copy, Debug)]
pub struct MatchEnd<'a> {
    pub skill: f64,
    pub epsilon: f64,
    pub stats: &'a MatchStats,
}

pub struct Learner {
    run_id: String,
    config: TrainConfig,
    files: RunFiles,
    /// A checkpoint every this many matches (and at the end).
    checkpoint_every: u64,
    trainer: Trainer,
    replay: ReplayBuffer,
    n_step: NStep,
    batch: HostBatch,
    matches: u64,
    global_steps: u64,
    updates_owed: f64,
    recent_wins: VecDeque<bool>,
    /// TD loss summed over the updates since the last finished match, and their number.
    loss_since_match: (f64, u64),
    /// The (matches, updates) of the last checkpoint saved or resumed from.
    last_checkpoint: Option<(u64, u64)>,
    wall_seconds_before: f64,
    session_started: Instant,
    steps_at_session_start: u64,
}

impl Learner {
    fn fresh(
        run_id: &str,
        config: TrainConfig,
        files: RunFiles,
        checkpoint_every: u64,
        compute: Compute,
    ) -> anyhow::Result<Learner> {
        config.validate()?;
        anyhow::ensure!(checkpoint_every > 0, "checkpoint interval must be at least one match");
        let network_seed = Stream::Network.seed(config.seed, &[]);
        Ok(Learner {
            run_id: run_id.to_string(),
            trainer: Trainer::new(config.update, network_seed, compute),
            replay: ReplayBuffer::new(config.replay_capacity, config.horizon, config.update.gamma),
            n_step: NStep::new(config.n_step, config.update.gamma, config.horizon),
            batch: HostBatch::with_capacity(config.batch_size),
            config,
            files,
            checkpoint_every,
            matches: 0,
            global_steps: 0,
            updates_owed: 0.0,
            recent_wins: VecDeque::with_capacity(WIN_RATE_WINDOW),
            loss_since_match: (0.0, 0),
            last_checkpoint: None,
            wall_seconds_before: 0.0,
            session_started: Instant::now(),
            steps_at_session_start: 0,
        })
    }

    /// A new run in `directory` (which must not hold one yet).
    pub fn create(
        directory: &Path,
        run_id: &str,
        config: TrainConfig,
        checkpoint_every: u64,
        compute: Compute,
    ) -> anyhow::Result<Learner> {
        config.validate()?;
        let files = RunFiles::create(directory, &config)?;
        Learner::fresh(run_id, config, files, checkpoint_every, compute)
    }

    /// Continues the run in `directory` from its latest checkpoint; the configuration must equal
    /// the saved one, except for the number of matches, which may grow.
    pub fn resume(
        directory: &Path,
        run_id: &str,
        config: TrainConfig,
        checkpoint_every: u64,
        compute: Compute,
    ) -> anyhow::Result<Learner> {
        let checkpoint = RunDirectory::new(directory).latest_checkpoint().ok_or_else(|| {
            anyhow::anyhow!("--resume: no checkpoint under {}", directory.display())
        })?;
        let sidecar: checkpoint::Sidecar<Progress> = checkpoint::read_sidecar(&checkpoint)?;
        let progress = sidecar.record;
        let saved = TrainConfig { matches: config.matches, ..progress.config.clone() };
        if saved != config {
            anyhow::bail!(
                "checkpoint {} was made with another configuration; saved: {}; given: {}",
                checkpoint.display(),
                serde_json::to_string(&progress.config)?,
                serde_json::to_string(&config)?
            );
        }
        config.validate()?;
        let files = RunFiles::reopen(directory, progress.matches)?;
        let mut learner = Learner::fresh(run_id, config, files, checkpoint_every, compute)?;
        if sidecar.architecture != learner.trainer.online().architecture() {
            anyhow::bail!(
                "checkpoint {} holds a {:?} network",
                checkpoint.display(),
                sidecar.architecture
            );
        }
        let state = checkpoint::load_state(&checkpoint)?;
        let tensor =
            |name: &str| state.get(name).with_context(|| format!("checkpoint lacks {name}"));
        let (online, target, optimizer) = learner.trainer.parts_mut();
        checkpoint::load_network(&checkpoint.join(checkpoint::ONLINE_FILE), online)?;
        if let Some(target) = target {
            checkpoint::load_network(&checkpoint.join(checkpoint::TARGET_FILE), target)?;
        }
        let steps = tensor("adam.steps")?.int64_value(&[0]) as u64;
        optimizer.restore(tensor("adam.first_moment")?, tensor("adam.second_moment")?, steps);
        learner.replay.restore(&state)?;
        learner.matches = progress.matches;
        learner.global_steps = progress.global_steps;
        learner.steps_at_session_start = progress.global_steps;
        learner.updates_owed = progress.updates_owed;
        learner.recent_wins = progress.recent_wins.into_iter().collect();
        learner.wall_seconds_before = progress.wall_seconds;
        learner.last_checkpoint = Some((progress.matches, progress.updates));
        tracing::info!(checkpoint = %checkpoint.display(), matches = learner.matches, "resuming");
        Ok(learner)
    }

    pub fn run_id(&self) -> &str {
        &self.run_id
    }

    pub fn config(&self) -> &TrainConfig {
        &self.config
    }

    pub fn directory(&self) -> &Path {
        self.files.directory()
    }

    /// Matches finished so far (by every actor).
    pub fn matches(&self) -> u64 {
        self.matches
    }

    /// The run has all its matches.
    pub fn training_over(&self) -> bool {
        self.matches >= self.config.matches
    }

    pub fn global_steps(&self) -> u64 {
        self.global_steps
    }

    pub fn updates(&self) -> u64 {
        self.trainer.updates()
    }

    pub fn trainer(&self) -> &Trainer {
        &self.trainer
    }

    pub fn replay(&self) -> &ReplayBuffer {
        &self.replay
    }

    /// Gradient steps owed under `updates_per_transition`.
    pub fn updates_owed(&self) -> f64 {
        self.updates_owed
    }

    /// Wall-clock seconds of training, counting the sessions before a resume.
    pub fn wall_seconds(&self) -> f64 {
        self.wall_seconds_before + self.session_started.elapsed().as_secs_f64()
    }

    /// The opponent skill of the next match to start.
    pub fn skill(&self) -> f64 {
        self.config.curriculum.skill(self.matches)
    }

    /// The exploration rate of the next match to start.
    pub fn epsilon(&self) -> f64 {
        self.config.epsilon.epsilon(self.matches)
    }

    /// Wins over the last 100 matches.
    pub fn win_rate(&self) -> f64 {
        self.recent_wins.iter().filter(|&&w| w).count() as f64
            / self.recent_wins.len().max(1) as f64
    }

    /// Takes in a (validated) batch (its transitions reach the buffer as n-step transitions);
    /// once the buffer holds `learning_starts`, each transition in it owes
    /// `updates_per_transition` gradient steps.
    pub fn insert(&mut self, batch: &TransitionBatch) {
        self.global_steps += batch.len() as u64;
        let before = self.replay.len();
        let inserted = self.n_step.take(batch, &mut self.replay);
        for k in 1..=inserted {
            if (before + k).min(self.replay.capacity()) >= self.config.learning_starts {
                self.updates_owed += self.config.updates_per_transition;
            }
        }
    }

    /// The buffer holds enough transitions to train.
    pub fn can_update(&self) -> bool {
        self.replay.len() >= self.config.learning_starts
    }

    /// At least one whole gradient step is owed.
    pub fn owes_update(&self) -> bool {
        self.updates_owed >= 1.0
    }

    /// One gradient step on a uniform sample of the buffer, paying one owed step (if any);
    /// returns the TD loss.
    pub fn update(&mut self, sampling: &mut impl Rng) -> f64 {
        self.updates_owed = (self.updates_owed - 1.0).max(0.0);
        self.replay.sample_into(self.config.batch_size, sampling, &mut self.batch);
        let loss = self.trainer.update(&self.batch).loss;
        match self.config.target_sync {
            TargetSync::Polyak(tau) => self.trainer.soft_update_target(tau),
            TargetSync::EveryUpdates(every) if self.updates().is_multiple_of(every) => {
                self.trainer.sync_target()
            }
            _ => {}
        }
        self.loss_since_match.0 += loss;
        self.loss_since_match.1 += 1;
        loss
    }

    /// Counts a finished match: the schedules advance, the target network is synced when due,
    /// its line goes into `train.jsonl` and TensorBoard, and a checkpoint is saved every
    /// `checkpoint_every` matches.
    pub fn finish_match(&mut self, end: MatchEnd) -> anyhow::Result<MatchRecord> {
        let index = self.matches;
        let won = end.stats.agent_won();
        self.matches += 1;
        if let TargetSync::EveryMatches(every) = self.config.target_sync {
            if self.matches.is_multiple_of(every) {
                self.trainer.sync_target();
            }
        }
        if self.recent_wins.len() == WIN_RATE_WINDOW {
            self.recent_wins.pop_front();
        }
        self.recent_wins.push_back(won);
        let (loss_sum, losses) = std::mem::take(&mut self.loss_since_match);
        let session_seconds = self.session_started.elapsed().as_secs_f64().max(1e-9);
        let record = MatchRecord {
            r#match: index,
            skill: end.skill,
            episode_return: end.stats.episode_return,
            steps: end.stats.steps,
            won,
            truncated: end.stats.truncated,
            epsilon: end.epsilon,
            mean_loss: (losses > 0).then(|| loss_sum / losses as f64),
            updates: self.updates(),
            global_steps: self.global_steps,
            win_rate_100: self.win_rate(),
            steps_per_second: (self.global_steps - self.steps_at_session_start) as f64
                / session_seconds,
            wall_seconds: self.wall_seconds(),
        };
        self.files.record_match(&record)?;
        if self.matches.is_multiple_of(self.checkpoint_every) {
            self.checkpoint()?;
        }
        Ok(record)
    }

    /// Saves a checkpoint of the current state, unless the last one holds it already.
    pub fn final_checkpoint(&mut self) -> anyhow::Result<()> {
        if self.last_checkpoint != Some((self.matches, self.updates())) {
            self.checkpoint()?;
        }
        Ok(())
    }

    fn checkpoint(&mut self) -> anyhow::Result<PathBuf> {
        let directory = self.files.checkpoint_directory(self.matches);
        self.save_checkpoint(&directory)?;
        self.last_checkpoint = Some((self.matches, self.updates()));
        // Only the newest checkpoints keep the training state (a replay buffer of millions of
        // transitions is most of a checkpoint): two, so that losing the newest still leaves one
        // to resume from. The older ones keep their networks for evaluation.
        let all = RunDirectory::new(self.files.directory()).all_checkpoints();
        for older in all.iter().rev().skip(RESUMABLE_CHECKPOINTS) {
            checkpoint::drop_training_state(older)?;
        }
        tracing::info!(
            matches = self.matches,
            updates = self.updates(),
            win_rate_100 = self.win_rate(),
            epsilon = self.epsilon(),
            skill = self.skill(),
            directory = %directory.display(),
            "checkpoint"
        );
        Ok(directory)
    }

    fn progress(&self) -> Progress {
        let (phase, skill) = self.config.curriculum.phase(self.matches);
        Progress {
            run_id: self.run_id.clone(),
            config: self.config.clone(),
            matches: self.matches,
            updates: self.trainer.updates(),
            global_steps: self.global_steps,
            updates_owed: self.updates_owed,
            epsilon: self.epsilon(),
            curriculum_phase: phase,
            skill,
            recent_wins: self.recent_wins.iter().copied().collect(),
            wall_seconds: self.wall_seconds(),
        }
    }

    /// Saves networks, optimiser, replay buffer and progress into a checkpoint directory.
    fn save_checkpoint(&self, directory: &Path) -> anyhow::Result<()> {
        let (first, second, steps) = self.trainer.optimizer().state();
        let mut state = vec![
            ("adam.first_moment".to_string(), first.shallow_clone()),
            ("adam.second_moment".to_string(), second.shallow_clone()),
            ("adam.steps".to_string(), Tensor::from_slice(&[steps as i64])),
        ];
        state.extend(self.replay.to_tensors());
        let progress = self.progress();
        let contents = CheckpointContents {
            online: self.trainer.online(),
            target: self.trainer.target(),
            state,
            record: &progress,
        };
        checkpoint::save(directory, &contents)?;
        Ok(())
    }
}
