//! `tennis-learner run`: the learner as a service over Zenoh. It subscribes to every actor's
//! transition batches and match summaries, validates them (what fails is counted by reason and
//! never reaches the buffer), takes each batch and summary once and in order (what an actor sent
//! again is dropped; each actor's own flow signal acknowledges what was taken from it), inserts
//! transitions into the replay buffer and trains under the rate limiter; it publishes weight snapshots every K updates (and whenever the schedule moves), keeps
//! the newest one for late joiners' queries, runs the curriculum, epsilon and target schedules on
//! the global match count, logs each match and checkpoints as `local` mode does, and reports its
//! status every few seconds. On a shutdown request it saves a final checkpoint and final weights.

use crate::learning::Learner;
use crate::rate_limiter::RateLimiter;
use crate::snapshot::{network_snapshot, weight_snapshot};
use anyhow::Context;
use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use std::collections::{BTreeMap, BTreeSet};
use std::time::{Duration, Instant};
use tennis_process::Shutdown;
use tennis_protocol::{
    receive, Admission, FlowControl, Header, Keys, LearnerStatus, Message, WeightSnapshot,
    FLOW_HEARTBEAT,
};
use tennis_sim::Stream;
use tennis_transport::{FlowSender, LeagueServer, LearnerInbox, StatusSender, WeightServer};
use zenoh::Session;

/// Transition batches taken from the queue before the learner trains again. Ingesting is cheap
/// (millions of transitions a second), and the rate limiter can only hold back what it has seen,
/// so the queue is drained almost whole each round.
const BATCHES_PER_ROUND: usize = 1024;
/// Gradient steps taken before the queue is looked at again.
const UPDATES_PER_ROUND: usize = 4;
/// How long an idle learner waits for data before looking at everything else again.
const IDLE_WAIT: Duration = Duration::from_millis(5);
/// News of batches taken in goes out at most this often.
const FLOW_NEWS: Duration = Duration::from_millis(5);
/// How long the final weights stay queryable before the session closes.
const FINAL_LINGER: Duration = Duration::from_secs(1);
/// A learner that heard from no actor in its session (resumed when the run was already over, its
/// actors still reconnecting) waits longer, so that they hear that training is over.
const FINAL_LINGER_UNHEARD: Duration = Duration::from_secs(8);
/// During the linger the final snapshot is published again this often, for actors that
/// (re)connect in the meantime.
const FINAL_REPEAT: Duration = Duration::from_millis(100);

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
    /// Per actor: the last match summary sequence number taken in.
    last_summary: BTreeMap<String, u64>,
    /// The actors with a batch or summary taken (or sent again) since their last flow signal.
    news: BTreeSet<String>,
    /// Batches and summaries dropped because they were taken already (sent again), and because
    /// they overtook a lost one (to be sent again).
    duplicates: u64,
    early: u64,
    rejected: BTreeMap<String, u64>,
    /// Weight snapshots published (queries answered aside) and their encoded bytes; flow signals
    /// the same, of which what went to every actor, and what went to each actor alone.
    snapshots: u64,
    snapshot_bytes: u64,
    flows: u64,
    flow_bytes: u64,
    flow_bytes_to_everyone: u64,
    flow_bytes_to: BTreeMap<String, u64>,
}

/// Whom a flow signal goes to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Recipients {
    /// Every actor taken from, each its acknowledgements, then every actor the signal without
    /// any (the pause changed, a heartbeat, the last signal).
    Everyone,
    /// The actors with something taken since their last signal.
    WithNews,
}

/// The two kinds of message an actor numbers, each in its own sequence.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum MessageKind {
    TransitionBatch,
    MatchSummary,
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

    /// Whether to take message `sequence` of an actor's `kind`; records it if so.
    fn admit(&mut self, kind: MessageKind, actor_id: &str, sequence: u64) -> bool {
        let taken = match kind {
            MessageKind::TransitionBatch => &mut self.last_sequence,
            MessageKind::MatchSummary => &mut self.last_summary,
        };
        match Admission::of(taken.get(actor_id).copied(), sequence) {
            Admission::Take => {
                taken.insert(actor_id.to_string(), sequence);
                self.news.insert(actor_id.to_string());
                true
            }
            Admission::Duplicate => {
                // Sent again: its acknowledgement was lost or late, so it goes out again soon.
                self.duplicates += 1;
                self.news.insert(actor_id.to_string());
                false
            }
            Admission::Early => {
                self.early += 1;
                false
            }
        }
    }
}

pub struct LearnerService<'a> {
    session: &'a Session,
    run_id: String,
    learner: Learner,
    options: ServiceOptions,
    sampling: Xoshiro256PlusPlus,
    limiter: RateLimiter,
    counters: Counters,
    /// The weights' channel: each snapshot published, the newest answered to queries.
    weights: WeightServer,
    /// The league's channel (self-play): each member published, the newest answered to queries.
    league: LeagueServer,
    /// The flow signal's channel: to each actor on its own key, and to everyone.
    flow: FlowSender,
    /// The status line's channel.
    status: StatusSender,
    /// The update count and the schedule (skill, epsilon) of the last snapshot published.
    published: Option<(u64, (f64, f64))>,
    started: Instant,
}

impl<'a> LearnerService<'a> {
    pub fn new(
        session: &'a Session,
        learner: Learner,
        options: ServiceOptions,
    ) -> anyhow::Result<LearnerService<'a>> {
        let seed = learner.config().seed;
        let sampling = Xoshiro256PlusPlus::seed_from_u64(
            Stream::ServiceSampling.seed(seed, &[learner.matches()]),
        );
        let run_id = learner.run_id().to_string();
        let keys = Keys::new(&run_id)?;
        let league_size = learner.config().sparring.as_ref().map_or(1, |s| s.league_size);
        Ok(LearnerService {
            session,
            weights: WeightServer::new(session, &keys)?,
            league: LeagueServer::new(session, &keys, league_size)?,
            flow: FlowSender::new(session, &keys),
            status: StatusSender::new(session, &keys),
            run_id,
            learner,
            limiter: RateLimiter::new(options.tolerance_updates),
            options,
            sampling,
            counters: Counters::default(),
            published: None,
            started: Instant::now(),
        })
    }

    fn free_running(&self) -> bool {
        self.learner.config().updates_per_transition == 0.0
    }

    /// Publishes the current weights; "latest wins", so only the last one must not drop.
    fn publish_weights(&mut self, last: bool) -> anyhow::Result<()> {
        let training_over = last && self.learner.training_over();
        let snapshot = weight_snapshot(&self.learner, &self.run_id, training_over);
        let bytes = self.weights.publish(snapshot, last)?;
        self.counters.snapshots += 1;
        self.counters.snapshot_bytes += bytes as u64;
        self.published = Some((self.learner.updates(), self.schedule()));
        Ok(())
    }

    /// The opponent checkpoints' networks as the league's first members, numbered down from
    /// the largest version so that no training snapshot's number meets theirs.
    fn publish_opponent_checkpoints(&mut self) -> anyhow::Result<()> {
        let snapshots: Vec<WeightSnapshot> = (self.learner.opponent_networks().iter().enumerate())
            .map(|(i, network)| {
                network_snapshot(&self.learner, network, u64::MAX - i as u64, &self.run_id, false)
            })
            .collect();
        snapshots.into_iter().try_for_each(|snapshot| self.publish_to_league(snapshot))
    }

    /// Publishes the online network as the league's newest member (as a local run's actor takes
    /// it: `LocalRun`).
    fn publish_league_member(&mut self) -> anyhow::Result<()> {
        let (online, version) = (self.learner.online(), self.learner.updates());
        self.publish_to_league(network_snapshot(
            &self.learner,
            online,
            version,
            &self.run_id,
            false,
        ))
    }

    fn publish_to_league(&mut self, member: WeightSnapshot) -> anyhow::Result<()> {
        let version = member.version;
        self.league.publish(member)?;
        tracing::info!(version, "league member");
        Ok(())
    }

    /// What actors are to play now: the curriculum's skill and the exploration rate.
    fn schedule(&self) -> (f64, f64) {
        (self.learner.skill(), self.learner.epsilon())
    }

    /// A snapshot is due every `publish_every_updates` updates and whenever the schedule moves
    /// (a fixed schedule's matches need no snapshot of their own).
    fn weights_due(&self) -> bool {
        match self.published {
            None => true,
            Some((updates, schedule)) => {
                self.learner.updates() >= updates + self.options.publish_every_updates
                    || self.schedule() != schedule
            }
        }
    }

    /// Whom a flow signal is due to: everyone on a change of the pause (`changed`) or a
    /// heartbeat, the actors with news at most every `FLOW_NEWS`.
    fn flow_due(&self, clock: &Clock, changed: bool) -> Option<Recipients> {
        if changed || clock.last_heartbeat.elapsed() >= FLOW_HEARTBEAT {
            Some(Recipients::Everyone)
        } else if !self.counters.news.is_empty() && clock.last_news.elapsed() >= FLOW_NEWS {
            Some(Recipients::WithNews)
        } else {
            None
        }
    }

    /// The flow signal: to each recipient on its own key, the pause, the window and that actor's
    /// acknowledgements only; to everyone, after a round to every actor, the pause and the
    /// window alone (an actor that heard that without its own knows the learner has taken
    /// nothing from it). So what a host receives grows with its own actors, not with all of
    /// them. It is repeated (news at most every `FLOW_NEWS`, a heartbeat every `FLOW_HEARTBEAT`),
    /// so one dropped under congestion is soon corrected, and the learner is never held up by a
    /// link that went dead; only the last one, the acknowledgement of the last batches taken,
    /// waits for room.
    fn publish_flow(
        &mut self,
        recipients: Recipients,
        last: bool,
        clock: &mut Clock,
    ) -> anyhow::Result<()> {
        let actors: BTreeSet<String> = match recipients {
            Recipients::Everyone => {
                let counters = &self.counters;
                counters.last_sequence.keys().chain(counters.last_summary.keys()).cloned().collect()
            }
            Recipients::WithNews => self.counters.news.clone(),
        };
        self.counters.news.clear();
        let signal = |received, summaries_received| FlowControl {
            header: Header::new(&self.run_id),
            paused: self.limiter.paused(),
            received,
            summaries_received,
            window_batches: self.options.window_batches,
        };
        let mut messages = Vec::with_capacity(actors.len() + 1);
        for actor in actors {
            let acknowledged = |taken: &BTreeMap<String, u64>| {
                taken.get(&actor).map(|&last| (actor.clone(), last)).into_iter().collect()
            };
            let flow = signal(
                acknowledged(&self.counters.last_sequence),
                acknowledged(&self.counters.last_summary),
            );
            messages.push((Some(actor), flow));
        }
        if recipients == Recipients::Everyone {
            messages.push((None, signal(BTreeMap::new(), BTreeMap::new())));
            clock.last_heartbeat = Instant::now();
        }
        clock.last_news = Instant::now();
        for (actor, flow) in messages {
            let bytes = self.flow.send(actor.as_deref(), flow, last)? as u64;
            self.counters.flows += 1;
            self.counters.flow_bytes += bytes;
            match actor {
                Some(actor) => *self.counters.flow_bytes_to.entry(actor).or_default() += bytes,
                None => self.counters.flow_bytes_to_everyone += bytes,
            }
        }
        Ok(())
    }

    fn take_transitions(&mut self, sample: &zenoh::sample::Sample) {
        let key = sample.key_expr().as_str();
        match receive(&sample.payload().to_bytes(), &self.run_id) {
            Ok(Message::Transitions(batch)) => {
                if self.counters.admit(
                    MessageKind::TransitionBatch,
                    &batch.actor_id,
                    batch.sequence,
                ) {
                    self.counters.transitions_received += batch.len() as u64;
                    self.learner.insert(&batch);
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
        if !self.counters.admit(MessageKind::MatchSummary, &summary.actor_id, summary.sequence) {
            return Ok(());
        }
        if !self.learner.training_over() {
            self.learner.finish_match(&summary.finished)?;
        }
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
            self.learner.update(&mut self.sampling);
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
            updates_owed = format!("{:.0}", self.learner.updates_owed()),
            paused = self.limiter.paused(),
            duplicates = self.counters.duplicates,
            early = self.counters.early,
            rejected = ?status.rejected,
            skill = self.learner.skill(),
            epsilon = format!("{:.3}", self.learner.epsilon()),
            "status"
        );
        Ok(self.status.send(status)?)
    }

    /// Takes in what has arrived: transitions first, so that a match's summary is never counted
    /// before its transitions.
    fn ingest(&mut self, inbox: &LearnerInbox) -> anyhow::Result<()> {
        for _ in 0..BATCHES_PER_ROUND {
            match inbox.try_transitions() {
                Some(sample) => self.take_transitions(&sample),
                None => break,
            }
        }
        while let Some(sample) = inbox.try_summary() {
            self.take_summary(&sample)?;
        }
        Ok(())
    }

    /// The flow signal: on a change of the rate limiter's pause, on news of batches taken in
    /// (at most every `FLOW_NEWS`), and as a heartbeat.
    fn pace(&mut self, clock: &mut Clock) -> anyhow::Result<()> {
        let changed = !self.free_running() && self.limiter.observe(self.learner.updates_owed());
        match self.flow_due(clock, changed) {
            Some(recipients) => self.publish_flow(recipients, false, clock),
            None => Ok(()),
        }
    }

    /// One round of the service loop: ingest, pace, train, publish, report.
    fn round(&mut self, inbox: &LearnerInbox, clock: &mut Clock) -> anyhow::Result<()> {
        self.ingest(inbox)?;
        self.pace(clock)?;
        let trained = self.train_round();
        if self.learner.league_member_due() {
            self.publish_league_member()?;
        }
        if self.weights_due() {
            self.publish_weights(false)?;
        }
        if !trained {
            if let Some(sample) = inbox.transitions_within(IDLE_WAIT) {
                self.take_transitions(&sample);
            }
        }
        self.report_status_when_due(clock)
    }

    /// The status, every `status_every`: while the last updates are paid for too, so that a
    /// dashboard (or a test waiting for transitions) never sees the learner go quiet.
    fn report_status_when_due(&self, clock: &mut Clock) -> anyhow::Result<()> {
        if clock.last_status.elapsed() >= self.options.status_every {
            self.report_status(&mut clock.window)?;
            clock.last_status = Instant::now();
        }
        Ok(())
    }

    /// The last transitions' gradient steps, as the paper's loop takes them before it ends; the
    /// actors stay held meanwhile (a lapsed hold would let them play on for nothing). What is
    /// still in flight is taken in and acknowledged: a learner that stopped reading would have
    /// its actors send everything again every second, and its router close its link.
    fn pay_what_is_owed(
        &mut self,
        inbox: &LearnerInbox,
        shutdown: &Shutdown,
        clock: &mut Clock,
    ) -> anyhow::Result<()> {
        let mut newly_held = self.limiter.hold();
        while !shutdown.requested() && self.learner.owes_update() {
            self.ingest(inbox)?;
            self.train_round();
            if let Some(recipients) = self.flow_due(clock, newly_held) {
                self.publish_flow(recipients, false, clock)?;
                newly_held = false;
            }
            self.report_status_when_due(clock)?;
        }
        Ok(())
    }

    /// Serves until the run has its matches or a shutdown is requested; then saves the final
    /// checkpoint and publishes the final weights.
    pub fn serve(mut self, shutdown: &Shutdown) -> anyhow::Result<ServiceReport> {
        let inbox = LearnerInbox::open(self.session, &self.run_id)?;
        self.publish_opponent_checkpoints()?;
        self.publish_weights(false)?;
        tracing::info!(
            run = %self.run_id,
            matches = self.learner.matches(),
            total = self.learner.config().matches,
            updates_per_transition = self.learner.config().updates_per_transition,
            "serving"
        );
        let updates_at_start = self.learner.updates();
        let mut clock = Clock {
            last_heartbeat: Instant::now(),
            last_news: Instant::now(),
            last_status: Instant::now(),
            window: StatusWindow {
                since: Instant::now(),
                transitions: self.counters.transitions_received,
                updates: updates_at_start,
            },
        };
        while !self.learner.training_over() && !shutdown.requested() {
            self.round(&inbox, &mut clock)?;
        }
        let finished = self.learner.training_over();
        if finished {
            self.pay_what_is_owed(&inbox, shutdown, &mut clock)?;
        }
        inbox.close()?;
        self.learner.final_checkpoint().context("final checkpoint")?;
        // The acknowledgement of the last batches taken, before the snapshot that ends the run.
        self.publish_flow(Recipients::Everyone, true, &mut clock)?;
        self.publish_weights(true)?;
        self.report_status(&mut clock.window)?;
        // Late queries for the final weights are still answered for a moment, and actors that
        // (re)connect meanwhile are told again that training is over.
        let linger = if self.counters.last_sequence.is_empty() {
            FINAL_LINGER_UNHEARD
        } else {
            FINAL_LINGER
        };
        let until = Instant::now() + linger;
        while Instant::now() < until && !shutdown.requested() {
            std::thread::sleep(FINAL_REPEAT);
            self.publish_weights(true)?;
        }
        let seconds = self.started.elapsed().as_secs_f64();
        let report = ServiceReport {
            matches: self.learner.matches(),
            updates: self.learner.updates(),
            updates_per_second: (self.learner.updates() - updates_at_start) as f64 / seconds,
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
            snapshots = self.counters.snapshots,
            snapshot_bytes = self.counters.snapshot_bytes,
            flows = self.counters.flows,
            flow_bytes = self.counters.flow_bytes,
            flow_bytes_to_everyone = self.counters.flow_bytes_to_everyone,
            flow_bytes_to_one_actor_at_most =
                self.counters.flow_bytes_to.values().max().copied().unwrap_or(0),
            "learner stopped"
        );
        Ok(report)
    }
}

/// When the service last signalled and reported.
struct Clock {
    last_heartbeat: Instant,
    last_news: Instant,
    last_status: Instant,
    window: StatusWindow,
}

struct StatusWindow {
    since: Instant,
    transitions: u64,
    updates: u64,
}
