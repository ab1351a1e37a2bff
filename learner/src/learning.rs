//! The learner's state, shared by both modes (`local` and `run`): the online and target networks
//! and their optimiser, the replay buffer, the credit of gradient steps owed under the replay
//! ratio, and the global match count that drives the curriculum, epsilon and target schedules;
//! with the checkpoint that saves and restores all of it.

use crate::config::TrainConfig;
use crate::replay::{ReplayBuffer, Transition};
use anyhow::Context;
use rand::Rng;
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;
use std::path::Path;
use tch::{Device, Tensor};
use tennis_dqn::checkpoint::{self, CheckpointContents};
use tennis_dqn::{HostBatch, Trainer};
use tennis_sim::derive_seed;

/// The network's stream, derived from the run seed.
const NETWORK_STREAM: u64 = 4;
const WIN_RATE_WINDOW: usize = 100;

/// What a checkpoint records besides tensors.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Progress {
    pub run_id: String,
    pub config: TrainConfig,
    pub matches: u64,
    pub updates: u64,
    /// Transitions inserted into the replay buffer.
    pub global_steps: u64,
    /// Fractional gradient steps owed under the replay ratio.
    pub update_credit: f64,
    pub epsilon: f64,
    pub curriculum_phase: usize,
    pub skill: f64,
    pub recent_wins: Vec<bool>,
    pub wall_seconds: f64,
}

pub struct Learner {
    run_id: String,
    config: TrainConfig,
    trainer: Trainer,
    replay: ReplayBuffer,
    batch: HostBatch,
    matches: u64,
    global_steps: u64,
    update_credit: f64,
    recent_wins: VecDeque<bool>,
    wall_seconds_before: f64,
}

impl Learner {
    pub fn new(run_id: &str, config: TrainConfig) -> anyhow::Result<Learner> {
        config.validate().map_err(anyhow::Error::msg)?;
        tch::set_num_threads(config.threads);
        let network_seed = derive_seed(&[config.seed, NETWORK_STREAM]);
        Ok(Learner {
            run_id: run_id.to_string(),
            trainer: Trainer::new(config.update, network_seed, Device::Cpu),
            replay: ReplayBuffer::new(config.replay_capacity),
            batch: HostBatch::with_capacity(config.batch_size),
            config,
            matches: 0,
            global_steps: 0,
            update_credit: 0.0,
            recent_wins: VecDeque::with_capacity(WIN_RATE_WINDOW),
            wall_seconds_before: 0.0,
        })
    }

    pub fn config(&self) -> &TrainConfig {
        &self.config
    }

    /// Matches finished so far (by every actor).
    pub fn matches(&self) -> u64 {
        self.matches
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

    /// Gradient steps owed under the replay ratio.
    pub fn update_credit(&self) -> f64 {
        self.update_credit
    }

    /// Wall-clock seconds of training before the checkpoint this run resumed from.
    pub fn wall_seconds_before(&self) -> f64 {
        self.wall_seconds_before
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

    /// Stores one transition; once the buffer holds `learning_starts`, each one owes
    /// `replay_ratio` gradient steps.
    pub fn insert(&mut self, transition: &Transition) {
        self.replay.push(transition);
        self.global_steps += 1;
        if self.can_update() {
            self.update_credit += self.config.replay_ratio;
        }
    }

    /// The buffer holds enough transitions to train.
    pub fn can_update(&self) -> bool {
        self.replay.len() >= self.config.learning_starts
    }

    /// At least one whole gradient step is owed.
    pub fn owes_update(&self) -> bool {
        self.update_credit >= 1.0
    }

    /// One gradient step on a uniform sample of the buffer, paying one step of credit (if any is
    /// owed); returns the TD loss.
    pub fn update(&mut self, sampling: &mut impl Rng) -> f64 {
        self.update_credit = (self.update_credit - 1.0).max(0.0);
        self.replay.sample_into(self.config.batch_size, sampling, &mut self.batch);
        self.trainer.update(&self.batch.to_tensors(Device::Cpu)).loss
    }

    /// Counts a finished match: the schedules advance, and the target network is synced every
    /// `target_sync_matches` matches.
    pub fn finish_match(&mut self, won: bool) {
        self.matches += 1;
        if self.matches.is_multiple_of(self.config.target_sync_matches) {
            self.trainer.sync_target();
        }
        if self.recent_wins.len() == WIN_RATE_WINDOW {
            self.recent_wins.pop_front();
        }
        self.recent_wins.push_back(won);
    }

    fn progress(&self, wall_seconds: f64) -> Progress {
        let (phase, skill) = self.config.curriculum.phase(self.matches);
        Progress {
            run_id: self.run_id.clone(),
            config: self.config.clone(),
            matches: self.matches,
            updates: self.trainer.updates(),
            global_steps: self.global_steps,
            update_credit: self.update_credit,
            epsilon: self.epsilon(),
            curriculum_phase: phase,
            skill,
            recent_wins: self.recent_wins.iter().copied().collect(),
            wall_seconds,
        }
    }

    /// Saves networks, optimiser, replay buffer and progress into a checkpoint directory.
    pub fn save_checkpoint(&self, directory: &Path, wall_seconds: f64) -> anyhow::Result<()> {
        let (first, second, steps) = self.trainer.optimizer().state();
        let mut state = vec![
            ("adam.first_moment".to_string(), first.shallow_clone()),
            ("adam.second_moment".to_string(), second.shallow_clone()),
            ("adam.steps".to_string(), Tensor::from_slice(&[steps as i64])),
        ];
        state.extend(self.replay.to_tensors());
        let progress = self.progress(wall_seconds);
        let contents = CheckpointContents {
            online: self.trainer.online(),
            target: self.trainer.target(),
            state,
            record: &progress,
        };
        checkpoint::save(directory, &contents)?;
        Ok(())
    }

    /// Restores a run from a checkpoint directory; its configuration must equal `config` except
    /// for the number of matches, which may grow.
    pub fn resume(run_id: &str, config: TrainConfig, directory: &Path) -> anyhow::Result<Learner> {
        let sidecar: checkpoint::Sidecar<Progress> = checkpoint::read_sidecar(directory)?;
        let progress = sidecar.record;
        let saved = TrainConfig { matches: config.matches, ..progress.config.clone() };
        if saved != config {
            anyhow::bail!(
                "checkpoint {} was made with another configuration:\n saved: {}\n given: {}",
                directory.display(),
                serde_json::to_string(&progress.config)?,
                serde_json::to_string(&config)?
            );
        }
        let mut learner = Learner::new(run_id, config)?;
        if sidecar.architecture != learner.trainer.online().architecture() {
            anyhow::bail!(
                "checkpoint {} holds a {:?} network",
                directory.display(),
                sidecar.architecture
            );
        }
        let state = checkpoint::load_state(directory)?;
        let tensor =
            |name: &str| state.get(name).with_context(|| format!("checkpoint lacks {name}"));
        let (online, target, optimizer) = learner.trainer.parts_mut();
        checkpoint::load_network(&directory.join(checkpoint::ONLINE_FILE), online)?;
        if let Some(target) = target {
            checkpoint::load_network(&directory.join(checkpoint::TARGET_FILE), target)?;
        }
        let steps = tensor("adam.steps")?.int64_value(&[0]) as u64;
        optimizer.restore(tensor("adam.first_moment")?, tensor("adam.second_moment")?, steps);
        learner
            .replay
            .restore(&state)
            .map_err(|e| anyhow::anyhow!("checkpoint replay buffer: {e}"))?;
        learner.matches = progress.matches;
        learner.global_steps = progress.global_steps;
        learner.update_credit = progress.update_credit;
        learner.recent_wins = progress.recent_wins.into_iter().collect();
        learner.wall_seconds_before = progress.wall_seconds;
        Ok(learner)
    }
}
