//! `tennis-learner local`: the paper's loop in one process, read top to bottom like CleanRL's
//! `dqn.py`. Each match: play epsilon-greedy at the curriculum's skill, store every transition,
//! one gradient step per environment step (the replay ratio) once the buffer holds a batch; then
//! decay epsilon, sync the target every few matches, log, and checkpoint.
//!
//! It runs the same actor (`tennis_actor::Lockstep`, one match at a time) and the same learner
//! (`Learner`) as the distributed system, joined in memory instead of over Zenoh. Every random
//! stream is seeded from (run seed, match index), and a checkpoint holds networks, optimiser and
//! replay buffer, so a resumed run continues exactly as the uninterrupted one.

use crate::config::TrainConfig;
use crate::learning::Learner;
use crate::run_files::{MatchRecord, RunFiles};
use crate::service::batch_transitions;
use indicatif::{ProgressBar, ProgressStyle};
use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use std::path::Path;
use std::time::Instant;
use tennis_actor::{Lockstep, PlaySchedule};
use tennis_protocol::TransitionBatch;
use tennis_sim::derive_seed;

/// The learner's sampling stream, derived from the run seed and the match index.
const SAMPLING_STREAM: u64 = 3;
const ACTOR_ID: &str = "local";

/// The learner and one actor playing one match at a time, joined in memory: every step's
/// transition goes into a batch the learner takes in at once.
pub struct LocalTrainer {
    learner: Learner,
    actor: Lockstep,
    batch: TransitionBatch,
}

/// What the actor is to play next, from the learner's schedules.
fn schedule(learner: &Learner) -> PlaySchedule {
    PlaySchedule {
        version: learner.updates(),
        match_config: learner.config().match_config(learner.skill()),
        epsilon: learner.epsilon(),
    }
}

impl LocalTrainer {
    pub fn new(run_id: &str, config: TrainConfig) -> anyhow::Result<LocalTrainer> {
        LocalTrainer::from_learner(Learner::new(run_id, config)?)
    }

    /// Restores a run from a checkpoint directory (see `Learner::resume`).
    pub fn resume(
        run_id: &str,
        config: TrainConfig,
        directory: &Path,
    ) -> anyhow::Result<LocalTrainer> {
        LocalTrainer::from_learner(Learner::resume(run_id, config, directory)?)
    }

    /// The actor starts at the learner's next match, so a resumed run plays on as it would have.
    pub fn from_learner(learner: Learner) -> anyhow::Result<LocalTrainer> {
        let seed = learner.config().seed;
        let actor = Lockstep::new(schedule(&learner), 1, seed, learner.matches())?;
        let batch = TransitionBatch::new("local", ACTOR_ID, 0, 0, 1);
        Ok(LocalTrainer { learner, actor, batch })
    }

    pub fn matches(&self) -> u64 {
        self.learner.matches()
    }

    /// Plays and learns from one match: after every step, the transition goes into the replay
    /// buffer and the gradient steps it owes are taken.
    pub fn play_match(&mut self) -> anyhow::Result<MatchRecord> {
        let started = Instant::now();
        let learner = &mut self.learner;
        let index = learner.matches();
        let mut sampling = Xoshiro256PlusPlus::seed_from_u64(derive_seed(&[
            learner.config().seed,
            SAMPLING_STREAM,
            index,
        ]));
        self.actor.apply(schedule(learner));
        let (mut loss_sum, mut losses) = (0.0, 0u64);
        let mut finished = Vec::with_capacity(1);
        while finished.is_empty() {
            self.batch.clear();
            self.actor.step(learner.trainer().online(), &mut self.batch, &mut finished)?;
            for transition in batch_transitions(&self.batch) {
                learner.insert(&transition);
                while learner.owes_update() {
                    loss_sum += learner.update(&mut sampling);
                    losses += 1;
                }
            }
        }
        let done = finished.pop().expect("a finished match");
        let stats = done.stats;
        learner.finish_match(stats.agent_won());
        let seconds = started.elapsed().as_secs_f64();
        Ok(MatchRecord {
            r#match: index,
            skill: done.skill,
            episode_return: stats.episode_return,
            steps: stats.steps,
            won: stats.agent_won(),
            truncated: stats.truncated,
            epsilon: done.epsilon,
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
