//! `tennis-learner local`: the paper's loop in one process, read top to bottom like CleanRL's
//! `dqn.py`. Each match: play epsilon-greedy at the curriculum's skill, store every transition,
//! one gradient step per environment step (the replay ratio) once the buffer holds a batch; then
//! decay epsilon, sync the target every few matches, log, and checkpoint.
//!
//! Every random stream is seeded from (run seed, match index), and a checkpoint holds networks,
//! optimiser and replay buffer, so a resumed run continues exactly as the uninterrupted one.

use crate::config::TrainConfig;
use crate::replay::{ReplayBuffer, Transition};
use crate::run_files::{MatchRecord, RunFiles};
use anyhow::Context;
use indicatif::{ProgressBar, ProgressStyle};
use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;
use std::path::Path;
use std::time::Instant;
use tch::{Device, Tensor};
use tennis_dqn::checkpoint::{self, CheckpointContents};
use tennis_dqn::{epsilon_greedy_batch, HostBatch, Trainer};
use tennis_sim::{derive_seed, Match};

/// Streams derived from the run seed.
const MATCH_STREAM: u64 = 1;
const EXPLORATION_STREAM: u64 = 2;
const SAMPLING_STREAM: u64 = 3;
const NETWORK_STREAM: u64 = 4;
const WIN_RATE_WINDOW: usize = 100;

/// What a checkpoint records besides tensors.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Progress {
    pub run_id: String,
    pub config: TrainConfig,
    pub matches: u64,
    pub updates: u64,
    pub global_steps: u64,
    /// Fractional gradient steps owed under the replay ratio.
    pub update_credit: f64,
    pub epsilon: f64,
    pub curriculum_phase: usize,
    pub skill: f64,
    pub recent_wins: Vec<bool>,
    pub wall_seconds: f64,
}

pub struct LocalTrainer {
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

impl LocalTrainer {
    pub fn new(run_id: &str, config: TrainConfig) -> anyhow::Result<LocalTrainer> {
        config.validate().map_err(anyhow::Error::msg)?;
        tch::set_num_threads(config.threads);
        let network_seed = derive_seed(&[config.seed, NETWORK_STREAM]);
        Ok(LocalTrainer {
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

    pub fn matches(&self) -> u64 {
        self.matches
    }

    pub fn trainer(&self) -> &Trainer {
        &self.trainer
    }

    fn win_rate(&self) -> f64 {
        self.recent_wins.iter().filter(|&&w| w).count() as f64
            / self.recent_wins.len().max(1) as f64
    }

    /// Plays and learns from one match.
    pub fn play_match(&mut self) -> anyhow::Result<MatchRecord> {
        let started = Instant::now();
        let index = self.matches;
        let seed = self.config.seed;
        let skill = self.config.curriculum.skill(index);
        let epsilon = self.config.epsilon.epsilon(index);
        let mut state =
            Match::new(self.config.match_config(skill), derive_seed(&[seed, MATCH_STREAM, index]))?;
        let mut explore =
            Xoshiro256PlusPlus::seed_from_u64(derive_seed(&[seed, EXPLORATION_STREAM, index]));
        let mut sampling =
            Xoshiro256PlusPlus::seed_from_u64(derive_seed(&[seed, SAMPLING_STREAM, index]));
        let (mut loss_sum, mut losses) = (0.0, 0u64);
        let mut observation = state.observation();
        while !state.is_over() {
            let mask = state.action_mask();
            let action = epsilon_greedy_batch(
                self.trainer.online(),
                &observation,
                &[mask],
                epsilon,
                &mut explore,
            )[0];
            let outcome = state.step(action)?;
            let next_observation = state.observation();
            self.replay.push(&Transition {
                observation,
                action: action.id() as u8,
                reward: outcome.reward as f32,
                next_observation,
                next_mask: state.action_mask(),
                terminated: outcome.terminated,
            });
            observation = next_observation;
            self.global_steps += 1;
            if self.replay.len() >= self.config.learning_starts {
                self.update_credit += self.config.replay_ratio;
                while self.update_credit >= 1.0 {
                    self.update_credit -= 1.0;
                    self.replay.sample_into(self.config.batch_size, &mut sampling, &mut self.batch);
                    let stats = self.trainer.update(&self.batch.to_tensors(Device::Cpu));
                    loss_sum += stats.loss;
                    losses += 1;
                }
            }
        }
        self.matches += 1;
        if self.matches.is_multiple_of(self.config.target_sync_matches) {
            self.trainer.sync_target();
        }
        let stats = state.into_stats();
        if self.recent_wins.len() == WIN_RATE_WINDOW {
            self.recent_wins.pop_front();
        }
        self.recent_wins.push_back(stats.agent_won());
        let seconds = started.elapsed().as_secs_f64();
        Ok(MatchRecord {
            r#match: index,
            skill,
            episode_return: stats.episode_return,
            steps: stats.steps,
            won: stats.agent_won(),
            truncated: stats.truncated,
            epsilon,
            mean_loss: (losses > 0).then(|| loss_sum / losses as f64),
            updates: self.trainer.updates(),
            global_steps: self.global_steps,
            win_rate_100: self.win_rate(),
            steps_per_second: f64::from(stats.steps) / seconds.max(1e-9),
            wall_seconds: 0.0,
        })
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
            epsilon: self.config.epsilon.epsilon(self.matches),
            curriculum_phase: phase,
            skill,
            recent_wins: self.recent_wins.iter().copied().collect(),
            wall_seconds,
        }
    }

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
    pub fn resume(
        run_id: &str,
        config: TrainConfig,
        directory: &Path,
    ) -> anyhow::Result<LocalTrainer> {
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
        let mut local = LocalTrainer::new(run_id, config)?;
        if sidecar.architecture != local.trainer.online().architecture() {
            anyhow::bail!(
                "checkpoint {} holds a {:?} network",
                directory.display(),
                sidecar.architecture
            );
        }
        let state = checkpoint::load_state(directory)?;
        let tensor =
            |name: &str| state.get(name).with_context(|| format!("checkpoint lacks {name}"));
        let (online, target, optimizer) = local.trainer.parts_mut();
        checkpoint::load_network(&directory.join(checkpoint::ONLINE_FILE), online)?;
        if let Some(target) = target {
            checkpoint::load_network(&directory.join(checkpoint::TARGET_FILE), target)?;
        }
        let steps = tensor("adam.steps")?.int64_value(&[0]) as u64;
        optimizer.restore(tensor("adam.first_moment")?, tensor("adam.second_moment")?, steps);
        local
            .replay
            .restore(&state)
            .map_err(|e| anyhow::anyhow!("checkpoint replay buffer: {e}"))?;
        local.matches = progress.matches;
        local.global_steps = progress.global_steps;
        local.update_credit = progress.update_credit;
        local.recent_wins = progress.recent_wins.into_iter().collect();
        local.wall_seconds_before = progress.wall_seconds;
        Ok(local)
    }
}

fn progress_bar(total: u64, done: u64) -> ProgressBar {
    let bar = ProgressBar::new(total).with_position(done);
    bar.set_style(
        ProgressStyle::with_template("[{elapsed_precise}] [{bar:30}] {pos}/{len} matches {msg}")
            .expect("valid template")
            .progress_chars("=> "),
    );
    bar
}

/// Runs (or resumes) a whole training run into `files`.
pub fn train(local: &mut LocalTrainer, files: &mut RunFiles) -> anyhow::Result<()> {
    let total = local.config.matches;
    let bar = progress_bar(total, local.matches);
    let started = Instant::now();
    let mut last_checkpoint = local.matches;
    while local.matches < total {
        let mut record = local.play_match()?;
        record.wall_seconds = local.wall_seconds_before + started.elapsed().as_secs_f64();
        files.record_match(&record)?;
        bar.set_message(format!(
            "win {:.2} | skill {:.2} | eps {:.3} | {:.0} steps/s",
            record.win_rate_100, record.skill, record.epsilon, record.steps_per_second
        ));
        bar.inc(1);
        if local.matches.is_multiple_of(local.config.checkpoint_every) || local.matches == total {
            local
                .save_checkpoint(&files.checkpoint_directory(local.matches), record.wall_seconds)?;
            last_checkpoint = local.matches;
            tracing::info!(
                matches = local.matches,
                updates = local.trainer.updates(),
                win_rate_100 = record.win_rate_100,
                epsilon = record.epsilon,
                skill = record.skill,
                "checkpoint"
            );
        }
    }
    bar.finish_and_clear();
    tracing::info!(
        matches = local.matches,
        last_checkpoint,
        seconds = started.elapsed().as_secs_f64(),
        "training finished"
    );
    Ok(())
}
