//! `tennis-learner local`: the training loop in one process, read top to bottom like CleanRL's
//! `dqn.py`. Each match: play epsilon-greedy at the curriculum's skill, store every transition,
//! take the gradient steps it owes (`updates_per_transition`; the paper: one per step) once the
//! buffer holds `learning_starts`; then decay epsilon, sync the target, log, and checkpoint.
//!
//! In a self-playing run the online network joins the actor's league every `league_every` updates.
//!
//! It runs the same actor (`tennis_actor::Lockstep`, one match at a time) and the same learner
//! (`Learner`, which also keeps the log and the checkpoints) as the distributed system, joined in
//! memory instead of over Zenoh. Every random stream is seeded from (run seed, match index), and
//! a checkpoint holds networks, optimiser and replay buffer, so a resumed run continues exactly as
//! the uninterrupted one.

use crate::league::member_copy;
use crate::learning::Learner;
use indicatif::{ProgressBar, ProgressStyle};
use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use tennis_actor::Lockstep;
use tennis_protocol::TransitionBatch;
use tennis_runlog::MatchRecord;
use tennis_sim::Stream;

const ACTOR_ID: &str = "local";

/// The learner and one actor playing one match at a time, joined in memory: every step's
/// transition goes into a batch the learner takes in at once.
pub struct LocalRun {
    learner: Learner,
    actor: Lockstep,
    batch: TransitionBatch,
}

impl LocalRun {
    /// The actor starts at the learner's next match, so a resumed run plays on as it would have.
    pub fn new(learner: Learner) -> anyhow::Result<LocalRun> {
        let seed = learner.config().seed;
        let schedule = learner.play_schedule();
        let mut actor = Lockstep::new(learner.updates(), schedule, 1, seed, learner.matches())?;
        for network in learner.opponent_networks() {
            actor.join_league(member_copy(network));
        }
        let batch = TransitionBatch::new(learner.run_id(), ACTOR_ID, 0, 0, 1);
        Ok(LocalRun { learner, actor, batch })
    }

    pub fn learner(&self) -> &Learner {
        &self.learner
    }

    /// Plays and learns from one match: after every step, the transition goes into the replay
    /// buffer and the gradient steps it owes are taken.
    pub fn play_match(&mut self) -> anyhow::Result<MatchRecord> {
        let learner = &mut self.learner;
        let seed = learner.config().seed;
        let mut sampling = Xoshiro256PlusPlus::seed_from_u64(
            Stream::LocalSampling.seed(seed, &[learner.matches()]),
        );
        self.actor.apply(learner.updates(), learner.play_schedule());
        let mut finished = Vec::with_capacity(1);
        while finished.is_empty() {
            self.batch.clear();
            self.batch.sequence += 1;
            self.actor.step(learner.playing(), &mut self.batch, &mut finished)?;
            learner.insert(&self.batch);
            while learner.owes_update() {
                learner.update(&mut sampling);
            }
            if learner.league_member_due() {
                self.actor.join_league(member_copy(learner.online()));
            }
        }
        let done = finished.pop().expect("a finished match");
        learner.finish_match(&done)
    }

    /// Plays (or resumes) the whole run, then saves the final checkpoint.
    pub fn train(&mut self) -> anyhow::Result<()> {
        let total = self.learner.config().matches;
        let bar = progress_bar(total, self.learner.matches());
        while !self.learner.training_over() {
            let record = self.play_match()?;
            bar.set_message(format!(
                "win {:.2} | skill {:.2} | eps {:.3} | {:.0} steps/s",
                record.win_rate_100, record.skill, record.epsilon, record.steps_per_second
            ));
            bar.inc(1);
        }
        self.learner.final_checkpoint()?;
        bar.finish_and_clear();
        tracing::info!(
            matches = self.learner.matches(),
            updates = self.learner.updates(),
            seconds = self.learner.wall_seconds(),
            "training finished"
        );
        Ok(())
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
