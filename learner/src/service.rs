//! `tennis-learner run`: the learner as a service over Zenoh. It subscribes to every actor's
//! transition batches and match summaries, validates them (what fails is counted by reason and
//! never reaches the buffer), inserts transitions into the replay buffer and trains under the rate
//! limiter; it publishes weight snapshots every K updates (and whenever the schedule moves), keeps
//! the newest one for late joiners' queries, runs the curriculum, epsilon and target schedules on
//! the global match count, logs each match and checkpoints as `local` mode does, and reports its
//! status every few seconds. On a shutdown request it saves a final checkpoint and final weights.

use crate::learning::Learner;
use crate::rate_limiter::RateLimiter;
use crate::replay::Transition;
use crate::run_files::{MatchRecord, RunFiles};
use crate::snapshot::weight_snapshot;
use anyhow::Context;
use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use std::collections::BTreeMap;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};
use tennis_protocol::{
    encode, receive, transport_error, FlowControl, Header, Keys, LearnerStatus, MatchSummary,
    Message, Shutdown, TransitionBatch,
};
use tennis_sim::{derive_seed, OBSERVATION_SIZE};
use zenoh::bytes::ZBytes;
use zenoh::qos::CongestionControl;
use zenoh::{Session, Wait};

/// The sampling stream of a service run, derived from the run seed and the matches already done.
const SERVICE_SAMPLING_STREAM: u64 = 5;
/// Transition batches taken from the queue before the learner trains again. Ingesting is cheap
/// (millions of transitions a second), and the rate limiter can only hold back what it has seen,
/// so the queue is drained almost whole each round.
const BATCHES_PER_ROUND: usize = 1024;
/// Gradient steps taken before the queue is looked at again.
const UPDATES_PER_ROUND: usize = 4;
/// How long an idle learner waits for data before looking at everything else again.
const IDLE_WAIT: Duration = Duration::from_millis(5);
/// The flow signal is repeated this often, so a lost one is soon corrected; actors hold a pause
/// only for a few of these (see the actor's lease).
pub const FLOW_HEARTBEAT: Duration = Duration::from_millis(500);
/// News of batches taken in goes out at most this often.
const FLOW_NEWS: Duration = Duration::from_millis(5);
/// How long the final weights stay queryable before the session closes.
const FINAL_LINGER: Duration = Duration::from_secs(1);

/// How the service runs, beyond the training configuration.
#[derive(Clone, Debug)]
pub struct ServiceOptions {
    /// A weight snapshot every this many updates.
    pub publish_every_updates: u64,
    /// Gradient steps owed beyond which actors are paused.
    pub tolerance_updates: f64,
    /// Batches an actor may publish beyond the last one the learner has taken in.
    pub window_batches: u64,
    pub status_every: Duration,
}

impl Default for ServiceOptions {
    fn default() -> ServiceOptions {
        ServiceOptions {
            publish_every_updates: 100,
            tolerance_updates: 1000.0,
            window_batches: 4,
            status_every: Duration::from_secs(5),
        }
    }
}

/// How a service run ended.
#[derive(Clone, Debug, PartialEq)]
pub struct ServiceReport {
    pub matches: u64,
    pub updates: u64,
    pub transitions_received: u64,
    pub rejected: BTreeMap<String, u64>,
    pub finished: bool,
    pub seconds: f64,
    pub updates_per_second: f64,
}

/// What was received, for the status line and its message.
#[derive(Default)]
struct Counters {
    transitions_received: u64,
    /// Per actor: the last batch sequence number taken in.
    last_sequence: BTreeMap<String, u64>,
    /// New batches since the last flow signal.
    news: bool,
    batches_missing: u64,
    rejected: BTreeMap<String, u64>,
}

impl Counters {
    fn reject(&mut self, reason: &str, detail: &dyn std::fmt::Display, key: &str) {
        let count = self.rejected.entry(reason.to_string()).or_default();
        *count += 1;
        // One clear line for the first of each kind, then one per thousand.
        if *count == 1 || count.is_multiple_of(1000) {
            tracing::warn!(reason, count = *count, key, "rejected a message: {detail}");
        }
    }

    /// Records an actor's batch sequence; a restarted actor starts again from zero.
    fn sequence(&mut self, actor_id: &str, sequence: u64) {
        self.news = true;
        if let Some(last) = self.last_sequence.insert(actor_id.to_string(), sequence) {
            if sequence > last + 1 {
                self.batches_missing += sequence - last - 1;
            }
        }
    }
}

/// A (validated) batch's transitions as the replay buffer stores them.
pub fn batch_transitions(batch: &TransitionBatch) -> impl Iterator<Item = Transition> + '_ {
    (0..batch.len()).map(move |i| {
        let rows = i * OBSERVATION_SIZE..(i + 1) * OBSERVATION_SIZE;
        Transition {
            observation: batch.observations.0[rows.clone()].try_into().expect("validated"),
            action: batch.actions.0[i],
            reward: batch.rewards.0[i],
            next_observation: batch.next_observations.0[rows].try_into().expect("validated"),
            next_mask: batch.next_mask(i),
            terminated: batch.terminated.0[i] == 1,
        }
    })
}

pub struct LearnerService<'a> {
    session: &'a Session,
    keys: Keys,
    run_id: String,
    learner: Learner,
    files: RunFiles,
    options: ServiceOptions,
    sampling: Xoshiro256PlusPlus,
    limiter: RateLimiter,
    counters: Counters,
    /// The newest encoded snapshot, answered to queries.
    latest_snapshot: Arc<Mutex<ZBytes>>,
    published: Option<(u64, u64)>,
    loss_since_match: (f64, u64),
    started: Instant,
}

impl<'a> LearnerService<'a> {
    pub fn new(
        session: &'a Session,
        run_id: &str,
        learner: Learner,
        files: RunFiles,
        options: ServiceOptions,
    ) -> anyhow::Result<LearnerService<'a>> {
        let seed = learner.config().seed;
        let sampling = Xoshiro256PlusPlus::seed_from_u64(derive_seed(&[
            seed,
            SERVICE_SAMPLING_STREAM,
            learner.matches(),
        ]));
        Ok(LearnerService {
            session,
            keys: Keys::new(run_id)?,
            run_id: run_id.to_string(),
            learner,
            files,
            limiter: RateLimiter::new(options.tolerance_updates),
            options,
            sampling,
            counters: Counters::default(),
            latest_snapshot: Arc::new(Mutex::new(ZBytes::new())),
            published: None,
            loss_since_match: (0.0, 0),
            started: Instant::now(),
        })
    }

    fn free_running(&self) -> bool {
        self.learner.config().replay_ratio == 0.0
    }

    fn total_matches(&self) -> u64 {
        self.learner.config().matches
    }

    fn wall_seconds(&self) -> f64 {
        self.learner.wall_seconds_before() + self.started.elapsed().as_secs_f64()
    }

    /// Publishes the current weights; "latest wins", so only the last one must not drop.
    fn publish_weights(&mut self, last: bool) -> anyhow::Result<()> {
        let training_over = last && self.learner.matches() >= self.total_matches();
        let snapshot = weight_snapshot(&self.learner, &self.run_id, training_over);
        let bytes = ZBytes::from(encode(&Message::Weights(snapshot)));
        *self.latest_snapshot.lock().expect("snapshot lock") = bytes.clone();
        let congestion = if last { CongestionControl::Block } else { CongestionControl::Drop };
        self.session
            .put(self.keys.weights(), bytes)
            .congestion_control(congestion)
            .wait()
            .map_err(transport_error("publishing weights"))?;
        self.published = Some((self.learner.updates(), self.learner.matches()));
        Ok(())
    }

    fn weights_due(&self) -> bool {
        match self.published {
            None => true,
            Some((updates, matches)) => {
                self.learner.updates() >= updates + self.options.publish_every_updates
                    || self.learner.matches() != matches
            }
        }
    }

    fn publish_flow(&mut self) -> anyhow::Result<()> {
        let flow = FlowControl {
            header: Header::new(&self.run_id),
            paused: self.limiter.paused(),
            received: self.counters.last_sequence.clone(),
            window_batches: self.options.window_batches,
        };
        self.counters.news = false;
        self.session
            .put(self.keys.flow(), encode(&Message::Flow(flow)))
            .congestion_control(CongestionControl::Block)
            .wait()
            .map_err(transport_error("publishing the flow signal"))?;
        Ok(())
    }

    fn take_transitions(&mut self, sample: &zenoh::sample::Sample) {
        let key = sample.key_expr().as_str();
        match receive(&sample.payload().to_bytes(), &self.run_id) {
            Ok(Message::Transitions(batch)) => {
                self.counters.sequence(&batch.actor_id, batch.sequence);
                self.counters.transitions_received += batch.len() as u64;
                for transition in batch_transitions(&batch) {
                    self.learner.insert(&transition);
                }
            }
            Ok(other) => self.counters.reject("unexpected_kind", &format!("{other:?}"), key),
            Err(rejection) => self.counters.reject(rejection.reason(), &rejection, key),
        }
    }

    fn take_summary(&mut self, sample: &zenoh::sample::Sample) -> anyhow::Result<()> {
        let key = sample.key_expr().as_str();
        let summary = match receive(&sample.payload().to_bytes(), &self.run_id) {
            Ok(Message::Summary(summary)) => summary,
            Ok(other) => {
                self.counters.reject("unexpected_kind", &format!("{other:?}"), key);
                return Ok(());
            }
            Err(rejection) => {
                self.counters.reject(rejection.reason(), &rejection, key);
                return Ok(());
            }
        };
        if self.learner.matches() >= self.total_matches() {
            return Ok(());
        }
        self.finish_match(&summary)
    }

    fn finish_match(&mut self, summary: &MatchSummary) -> anyhow::Result<()> {
        let index = self.learner.matches();
        let stats = &summary.stats;
        self.learner.finish_match(stats.agent_won());
        let (loss_sum, losses) = std::mem::take(&mut self.loss_since_match);
        let seconds = self.started.elapsed().as_secs_f64();
        let record = MatchRecord {
            r#match: index,
            skill: summary.skill,
            episode_return: stats.episode_return,
            steps: stats.steps,
            won: stats.agent_won(),
            truncated: stats.truncated,
            epsilon: summary.epsilon,
            mean_loss: (losses > 0).then(|| loss_sum / losses as f64),
            updates: self.learner.updates(),
            global_steps: self.learner.global_steps(),
            win_rate_100: self.learner.win_rate(),
            steps_per_second: self.counters.transitions_received as f64 / seconds.max(1e-9),
            wall_seconds: self.wall_seconds(),
        };
        self.files.record_match(&record)?;
        let matches = self.learner.matches();
        if matches.is_multiple_of(self.learner.config().checkpoint_every) {
            self.checkpoint()?;
        }
        Ok(())
    }

    fn checkpoint(&self) -> anyhow::Result<()> {
        let directory = self.files.checkpoint_directory(self.learner.matches());
        self.learner.save_checkpoint(&directory, self.wall_seconds())?;
        tracing::info!(
            matches = self.learner.matches(),
            updates = self.learner.updates(),
            win_rate_100 = self.learner.win_rate(),
            directory = %directory.display(),
            "checkpoint"
        );
        Ok(())
    }

    fn train_round(&mut self) -> bool {
        let mut trained = false;
        for _ in 0..UPDATES_PER_ROUND {
            let allowed = if self.free_running() {
                self.learner.can_update()
            } else {
                self.learner.owes_update()
            };
            if !allowed {
                break;
            }
            let loss = self.learner.update(&mut self.sampling);
            self.loss_since_match.0 += loss;
            self.loss_since_match.1 += 1;
            trained = true;
        }
        trained
    }

    fn status(&self, window: &mut StatusWindow) -> LearnerStatus {
        let seconds = window.since.elapsed().as_secs_f64().max(1e-9);
        let transitions = self.counters.transitions_received;
        let updates = self.learner.updates();
        let status = LearnerStatus {
            header: Header::new(&self.run_id),
            updates,
            transitions_received: transitions,
            buffer_len: self.learner.replay().len() as u64,
            actors_seen: self.counters.last_sequence.len() as u32,
            transitions_per_second: (transitions - window.transitions) as f64 / seconds,
            updates_per_second: (updates - window.updates) as f64 / seconds,
            rejected: self.counters.rejected.clone(),
        };
        *window = StatusWindow { since: Instant::now(), transitions, updates };
        status
    }

    fn report_status(&self, window: &mut StatusWindow) -> anyhow::Result<()> {
        let status = self.status(window);
        tracing::info!(
            matches = self.learner.matches(),
            transitions_per_second = format!("{:.0}", status.transitions_per_second),
            updates_per_second = format!("{:.0}", status.updates_per_second),
            buffer = format!("{}/{}", status.buffer_len, self.learner.replay().capacity()),
            actors_seen = status.actors_seen,
            credit_owed = format!("{:.0}", self.learner.update_credit()),
            paused = self.limiter.paused(),
            batches_missing = self.counters.batches_missing,
            rejected = ?status.rejected,
            skill = self.learner.skill(),
            epsilon = format!("{:.3}", self.learner.epsilon()),
            "status"
        );
        self.session
            .put(self.keys.learner_status(), encode(&Message::LearnerStatus(status)))
            .wait()
            .map_err(transport_error("publishing the status"))?;
        Ok(())
    }

    /// Serves until the run has its matches or a shutdown is requested; then saves the final
    /// checkpoint and publishes the final weights.
    pub fn serve(mut self, shutdown: &Shutdown) -> anyhow::Result<ServiceReport> {
        let transitions = self
            .session
            .declare_subscriber(self.keys.all_transitions())
            .wait()
            .map_err(transport_error("subscribing to transitions"))?;
        let summaries = self
            .session
            .declare_subscriber(self.keys.all_summaries())
            .wait()
            .map_err(transport_error("subscribing to summaries"))?;
        let latest = self.latest_snapshot.clone();
        let _queryable = self
            .session
            .declare_queryable(self.keys.weights())
            .callback(move |query| {
                let bytes = latest.lock().expect("snapshot lock").clone();
                if !bytes.is_empty() {
                    let key = query.key_expr().clone();
                    if let Err(e) = query.reply(key, bytes).wait() {
                        tracing::warn!("answering a weights query: {e}");
                    }
                }
            })
            .wait()
            .map_err(transport_error("declaring the weights queryable"))?;
        self.publish_weights(false)?;
        tracing::info!(
            run = %self.run_id,
            matches = self.learner.matches(),
            total = self.total_matches(),
            updates_per_transition = self.learner.config().replay_ratio,
            "serving"
        );
        let window_start_updates = self.learner.updates();
        let mut window = StatusWindow {
            since: Instant::now(),
            transitions: self.counters.transitions_received,
            updates: self.learner.updates(),
        };
        let mut last_status = Instant::now();
        let mut last_flow = Instant::now();
        while self.learner.matches() < self.total_matches() && !shutdown.requested() {
            // Transitions first, so a match's summary is not counted before its transitions.
            for _ in 0..BATCHES_PER_ROUND {
                match transitions.try_recv() {
                    Ok(Some(sample)) => self.take_transitions(&sample),
                    _ => break,
                }
            }
            while let Ok(Some(sample)) = summaries.try_recv() {
                self.take_summary(&sample)?;
            }
            let changed =
                !self.free_running() && self.limiter.observe(self.learner.update_credit());
            let since = last_flow.elapsed();
            if changed || (self.counters.news && since >= FLOW_NEWS) || since >= FLOW_HEARTBEAT {
                self.publish_flow()?;
                last_flow = Instant::now();
            }
            let trained = self.train_round();
            if self.weights_due() {
                self.publish_weights(false)?;
            }
            if !trained {
                if let Ok(Some(sample)) = transitions.recv_timeout(IDLE_WAIT) {
                    self.take_transitions(&sample);
                }
            }
            if last_status.elapsed() >= self.options.status_every {
                self.report_status(&mut window)?;
                last_status = Instant::now();
            }
        }
        let finished = self.learner.matches() >= self.total_matches();
        // The last transitions' gradient steps, as the paper's loop takes them before it ends.
        while finished && !shutdown.requested() && self.learner.owes_update() {
            self.train_round();
            // Actors stay held meanwhile: a lapsed hold would let them play on for nothing.
            if last_flow.elapsed() >= FLOW_HEARTBEAT {
                self.publish_flow()?;
                last_flow = Instant::now();
            }
        }
        for subscriber in [transitions, summaries] {
            subscriber.undeclare().wait().map_err(transport_error("undeclaring"))?;
        }
        self.checkpoint().context("final checkpoint")?;
        self.publish_weights(true)?;
        self.report_status(&mut window)?;
        // Late queries for the final weights are still answered for a moment.
        std::thread::sleep(FINAL_LINGER);
        let seconds = self.started.elapsed().as_secs_f64();
        let updates_this_session = self.learner.updates() - window_start_updates;
        let report = ServiceReport {
            matches: self.learner.matches(),
            updates: self.learner.updates(),
            updates_per_second: updates_this_session as f64 / seconds,
            transitions_received: self.counters.transitions_received,
            rejected: self.counters.rejected.clone(),
            finished,
            seconds,
        };
        tracing::info!(
            matches = report.matches,
            updates = report.updates,
            transitions = report.transitions_received,
            updates_per_transition =
                report.updates as f64 / self.learner.global_steps().max(1) as f64,
            finished,
            seconds = report.seconds,
            updates_per_second = report.updates_per_second,
            "learner stopped"
        );
        Ok(report)
    }
}

struct StatusWindow {
    since: Instant,
    transitions: u64,
    updates: u64,
}
