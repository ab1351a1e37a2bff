//! `tennis-learner local`: the paper's loop in one process, read top to bottom like CleanRL's
//! `dqn.py`. Each match: play epsilon-greedy at the curriculum's skill, store every transition,
//! one gradient step per environment step (the replay ratio) once the buffer holds a batch; then
//! decay epsilon, sync the target every few matches, log, and checkpoint.
//!
//! Every random stream is seeded from (run seed, match index), and a checkpoint holds networks,
//! optimiser and replay buffer, so a resumed run continues exactly as the uninterrupted one.

use crate::config::TrainConfig;
use crate::learning::Learner;
use crate::replay::Transition;
use crate::run_files::{MatchRecord, RunFiles};
use indicatif::{ProgressBar, ProgressStyle};
use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use std::path::Path;
use std::time::Instant;
use tennis_dqn::epsilon_greedy_batch;
use tennis_sim::{derive_seed, Match};

/// Streams derived from the run seed.
const MATCH_STREAM: u64 = 1;
const EXPLORATION_STREAM: u64 = 2;
const SAMPLING_STREAM: u64 = 3;

/// The learner and the one actor of the paper's loop, joined directly.
pub struct LocalTrainer {
    learner: Learner,
}

impl LocalTrainer {
    pub fn new(run_id: &str, config: TrainConfig) -> anyhow::Result<LocalTrainer> {
        Ok(LocalTrainer { learner: Learner::new(run_id, config)? })
    }

    /// Restores a run from a checkpoint directory (see `Learner::resume`).
    pub fn resume(
        run_id: &str,
        config: TrainConfig,
        directory: &Path,
    ) -> anyhow::Result<LocalTrainer> {
        Ok(LocalTrainer { learner: Learner::resume(run_id, config, directory)? })
    }

    pub fn from_learner(learner: Learner) -> LocalTrainer {
        LocalTrainer { learner }
    }

    pub fn matches(&self) -> u64 {
        self.learner.matches()
    }

    pub fn learner(&self) -> &Learner {
        &self.learner
    }

    /// Plays and learns from one match.
    pub fn play_match(&mut self) -> anyhow::Result<MatchRecord> {
        let started = Instant::now();
        let learner = &mut self.learner;
        let index = learner.matches();
        let seed = learner.config().seed;
        let skill = learner.skill();
        let epsilon = learner.epsilon();
        let mut state = Match::new(
            learner.config().match_config(skill),
            derive_seed(&[seed, MATCH_STREAM, index]),
        )?;
        let mut explore =
            Xoshiro256PlusPlus::seed_from_u64(derive_seed(&[seed, EXPLORATION_STREAM, index]));
        let mut sampling =
            Xoshiro256PlusPlus::seed_from_u64(derive_seed(&[seed, SAMPLING_STREAM, index]));
        let (mut loss_sum, mut losses) = (0.0, 0u64);
        let mut observation = state.observation();
        while !state.is_over() {
            let mask = state.action_mask();
            let online = learner.trainer().online();
            let action =
                epsilon_greedy_batch(online, &observation, &[mask], epsilon, &mut explore)[0];
            let outcome = state.step(action)?;
            let next_observation = state.observation();
            learner.insert(&Transition {
                observation,
                action: action.id() as u8,
                reward: outcome.reward as f32,
                next_observation,
                next_mask: state.action_mask(),
                terminated: outcome.terminated,
            });
            observation = next_observation;
            while learner.owes_update() {
                loss_sum += learner.update(&mut sampling);
                losses += 1;
            }
        }
        let stats = state.into_stats();
        learner.finish_match(stats.agent_won());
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
            updates: learner.updates(),
            global_steps: learner.global_steps(),
            win_rate_100: learner.win_rate(),
            steps_per_second: f64::from(stats.steps) / seconds.max(1e-9),
            wall_seconds: 0.0,
        })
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
    let total = local.learner.config().matches;
    let checkpoint_every = local.learner.config().checkpoint_every;
    let bar = progress_bar(total, local.matches());
    let started = Instant::now();
    let mut last_checkpoint = local.matches();
    while local.matches() < total {
        let mut record = local.play_match()?;
        record.wall_seconds = local.learner.wall_seconds_before() + started.elapsed().as_secs_f64();
        files.record_match(&record)?;
        bar.set_message(format!(
            "win {:.2} | skill {:.2} | eps {:.3} | {:.0} steps/s",
            record.win_rate_100, record.skill, record.epsilon, record.steps_per_second
        ));
        bar.inc(1);
        let matches = local.matches();
        if matches.is_multiple_of(checkpoint_every) || matches == total {
            local
                .learner
                .save_checkpoint(&files.checkpoint_directory(matches), record.wall_seconds)?;
            last_checkpoint = matches;
            tracing::info!(
                matches,
                updates = local.learner.updates(),
                win_rate_100 = record.win_rate_100,
                epsilon = record.epsilon,
                skill = record.skill,
                "checkpoint"
            );
        }
    }
    bar.finish_and_clear();
    tracing::info!(
        matches = local.matches(),
        last_checkpoint,
        seconds = started.elapsed().as_secs_f64(),
        "training finished"
    );
    Ok(())
}
