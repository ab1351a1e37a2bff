//! The actor process over Zenoh: asks for the newest weights when it starts (so a late joiner
//! never waits for the next publication), then plays in lockstep, applying each new snapshot
//! between steps; publishes transition batches (by size or by time, whichever comes first, and at
//! the end of each match so that no summary overtakes its transitions) and match summaries with
//! blocking congestion control, and logs its status now and then. The learner's flow signal
//! holds it back while the rate limiter pauses actors or while too many of its batches are not
//! yet taken in (until the first signal arrives, a window of four batches). A hold is a lease
//! that lapses if the learner goes quiet, so an actor whose learner went away keeps playing on
//! its last weights and feeds the learner again when it returns. What the flow signal has not
//! acknowledged is kept and sent again (`tennis_transport::ActorSender`), so nothing published
//! while the learner was out of reach is lost; an actor restarted under its id numbers on from
//! what the learner took. In a self-playing run it follows the league too, each member joining
//! its pool of opponents. It stops on the learner's last snapshot or on a shutdown request.

use crate::flow_lease::FlowLease;
use crate::lockstep::Lockstep;
use std::time::{Duration, Instant};
use tennis_dqn::{network_from_snapshot, QNetwork};
use tennis_process::Shutdown;
use tennis_protocol::{
    FinishedMatch, Header, Keys, MatchSummary, PlaySchedule, TransitionBatch, WeightSnapshot,
};
use tennis_transport::{ActorSender, FlowFrom, FlowInbox, LeagueClient, WeightClient};
use zenoh::Session;

/// How often a paused actor looks at its subscriptions again.
const PAUSED_POLL: Duration = Duration::from_millis(2);
/// A query nobody answered is asked again after this long.
const QUERY_AGAIN: Duration = Duration::from_millis(200);
/// A waiting actor says so this often.
const WAITING_NOTICE: Duration = Duration::from_secs(5);
/// How long a starting actor listens for the flow signal, to number on from what the learner
/// already took from an actor of its id (a few heartbeats).
const NUMBERING_WAIT: Duration = Duration::from_millis(1500);

#[derive(Clone, Debug)]
pub struct ActorOptions {
    pub run_id: String,
    pub actor_id: String,
    pub seed: u64,
    /// Matches played side by side.
    pub lockstep: usize,
    /// A batch is published once it holds this many transitions...
    pub batch_transitions: usize,
    /// ...or once it is this old.
    pub flush_every: Duration,
    /// Play at this skill instead of the curriculum's.
    pub fixed_skill: Option<f64>,
    pub status_every: Duration,
}

/// What an actor did, when it stops.
#[derive(Clone, Debug, PartialEq)]
pub struct ActorReport {
    pub matches: u64,
    pub steps: u64,
    pub batches: u64,
    /// Transitions in batches the learner acknowledged, and in batches it had not when the
    /// actor stopped (sent after the run was over, or lost with no time left to send again).
    pub transitions_acknowledged: u64,
    pub transitions_unacknowledged: u64,
    /// Batches and summaries sent again because acknowledgements stalled.
    pub resent: u64,
    pub snapshots_applied: u64,
    /// League members (past snapshots, self-play) taken into its pool of opponents.
    pub league_members: u64,
    pub training_over: bool,
    pub steps_per_second: f64,
}

pub struct ActorService<'a> {
    session: &'a Session,
    keys: Keys,
    options: ActorOptions,
    batch: TransitionBatch,
    batch_started: Instant,
    sequence: u64,
    summary_sequence: u64,
    /// Batches published this session, and their numbering's start.
    batches: u64,
    matches: u64,
    snapshots_applied: u64,
    league_members: u64,
    started: Instant,
}

impl<'a> ActorService<'a> {
    pub fn new(session: &'a Session, options: ActorOptions) -> anyhow::Result<ActorService<'a>> {
        let keys = Keys::new(&options.run_id)?;
        keys.transitions(&options.actor_id)?;
        if let Some(skill) = options.fixed_skill {
            anyhow::ensure!((0.0..=1.0).contains(&skill), "--skill {skill} is outside [0, 1]");
        }
        let batch = TransitionBatch::new(
            &options.run_id,
            &options.actor_id,
            0,
            0,
            options.batch_transitions,
        );
        Ok(ActorService {
            session,
            keys,
            batch,
            batch_started: Instant::now(),
            sequence: 0,
            summary_sequence: 0,
            batches: 0,
            matches: 0,
            snapshots_applied: 0,
            league_members: 0,
            started: Instant::now(),
            options,
        })
    }

    /// A snapshot as the actor plays it: the network, and the schedule (with the skill unless it
    /// is fixed).
    fn take(&self, snapshot: &WeightSnapshot) -> anyhow::Result<(QNetwork, PlaySchedule)> {
        let network = network_from_snapshot(snapshot)?;
        let mut schedule = snapshot.schedule.clone();
        if let Some(skill) = self.options.fixed_skill {
            schedule.match_config.skill = skill;
        }
        Ok((network, schedule))
    }

    /// Asks for the newest weights until the learner answers (or a shutdown is requested).
    fn first_snapshot(
        &self,
        weights: &WeightClient,
        shutdown: &Shutdown,
    ) -> anyhow::Result<Option<WeightSnapshot>> {
        let mut waiting_since = Instant::now();
        while !shutdown.requested() {
            if let Some(snapshot) = weights.query()? {
                return Ok(Some(snapshot));
            }
            if waiting_since.elapsed() >= WAITING_NOTICE {
                tracing::info!(key = %self.keys.weights(), "waiting for the learner's weights");
                waiting_since = Instant::now();
            }
            std::thread::sleep(QUERY_AGAIN);
        }
        Ok(None)
    }

    fn publish_batch(
        &mut self,
        sender: &mut ActorSender,
        policy_version: u64,
    ) -> anyhow::Result<()> {
        if !self.batch.is_empty() {
            let next = TransitionBatch::new(
                &self.options.run_id,
                &self.options.actor_id,
                self.sequence + 1,
                policy_version,
                self.options.batch_transitions,
            );
            sender.send_transitions(std::mem::replace(&mut self.batch, next))?;
            self.sequence += 1;
            self.batches += 1;
        }
        self.batch.policy_version = policy_version;
        self.batch_started = Instant::now();
        Ok(())
    }

    fn publish_summary(
        &mut self,
        sender: &mut ActorSender,
        done: FinishedMatch,
    ) -> anyhow::Result<()> {
        let summary = MatchSummary {
            header: Header::new(&self.options.run_id),
            actor_id: self.options.actor_id.clone(),
            sequence: self.summary_sequence,
            finished: done,
        };
        self.summary_sequence += 1;
        self.matches += 1;
        sender.send_summary(summary)?;
        Ok(())
    }

    /// Numbers on from the last batch and summary the learner took from an actor of this id (one
    /// restarted), if it sends this id a signal of its own; otherwise (two signals to everyone
    /// and none of its own: a whole round of the learner's signals without it) from zero.
    fn number_on(&mut self, flow: &FlowInbox) {
        let until = Instant::now() + NUMBERING_WAIT;
        let mut rounds = 0;
        while Instant::now() < until && rounds < 2 {
            match flow.try_next() {
                Some((FlowFrom::Own, signal)) => {
                    let id = &self.options.actor_id;
                    self.sequence = signal.received.get(id).map_or(0, |last| last + 1);
                    self.summary_sequence =
                        signal.summaries_received.get(id).map_or(0, |last| last + 1);
                    self.batch.sequence = self.sequence;
                    return;
                }
                Some((FlowFrom::Everyone, _)) => rounds += 1,
                None => std::thread::sleep(PAUSED_POLL),
            }
        }
    }

    /// The actor's status line in its log.
    fn log_status(&self, lockstep: &Lockstep, paused: bool) {
        let steps_per_second = lockstep.steps() as f64 / self.started.elapsed().as_secs_f64();
        tracing::info!(
            actor = %self.options.actor_id,
            matches = self.matches,
            steps = lockstep.steps(),
            steps_per_second = format!("{steps_per_second:.0}"),
            policy_version = lockstep.policy_version(),
            paused,
            "status"
        );
    }

    /// Plays until the learner's last snapshot arrives or a shutdown is requested.
    pub fn serve(mut self, shutdown: &Shutdown) -> anyhow::Result<ActorReport> {
        let mut sender =
            ActorSender::open(self.session, &self.options.run_id, &self.options.actor_id)?;
        let weights = WeightClient::new(self.session, &self.options.run_id)?;
        let flow = FlowInbox::open(self.session, &self.options.run_id, &self.options.actor_id)?;
        let Some(snapshot) = self.first_snapshot(&weights, shutdown)? else {
            return Ok(self.report(&sender, 0, false));
        };
        self.number_on(&flow);
        tracing::info!(
            actor = %self.options.actor_id,
            version = snapshot.version,
            matches = snapshot.matches,
            seconds = self.started.elapsed().as_secs_f64(),
            "first weights"
        );
        let mut training_over = snapshot.training_over;
        let mut league = match &snapshot.schedule.sparring {
            Some(sparring) if sparring.league_share > 0.0 => {
                Some(LeagueClient::new(self.session, &self.options.run_id)?)
            }
            _ => None,
        };
        let (mut network, schedule) = self.take(&snapshot)?;
        let (lockstep_width, seed) = (self.options.lockstep, self.options.seed);
        let mut lockstep = Lockstep::new(snapshot.version, schedule, lockstep_width, seed, 0)?;
        self.snapshots_applied = 1;
        self.batch.policy_version = snapshot.version;
        let mut finished = Vec::new();
        let mut lease = FlowLease::new(&self.options.run_id, Instant::now());
        let mut last_status = Instant::now();
        while !training_over && !shutdown.requested() {
            // Always the newest: a learner resumed from a checkpoint counts from there.
            if let Some(snapshot) = weights.try_newest() {
                training_over = snapshot.training_over;
                let schedule;
                (network, schedule) = self.take(&snapshot)?;
                lockstep.apply(snapshot.version, schedule);
                self.snapshots_applied += 1;
            }
            while let Some(member) = league.as_mut().and_then(LeagueClient::try_next) {
                lockstep.join_league(network_from_snapshot(&member)?);
                self.league_members += 1;
            }
            match flow.try_next() {
                Some((FlowFrom::Own, signal)) => {
                    sender.acknowledged(&signal);
                    let id = &self.options.actor_id;
                    lease.observe_own(signal, id, self.sequence, Instant::now());
                }
                Some((FlowFrom::Everyone, signal)) => {
                    lease.observe_everyone(signal, self.sequence, Instant::now())
                }
                None => {}
            }
            let now = Instant::now();
            // Only while the learner is heard from: before, nothing has a route to it.
            if lease.is_live(now) {
                sender.resend_due()?;
            }
            let held = lease.holds(&self.options.actor_id, self.sequence, now);
            let paused = held || sender.full();
            if last_status.elapsed() >= self.options.status_every {
                self.log_status(&lockstep, paused);
                last_status = Instant::now();
            }
            if paused {
                std::thread::sleep(PAUSED_POLL);
                continue;
            }
            lockstep.step(&network, &mut self.batch, &mut finished)?;
            if self.batch.len() >= self.options.batch_transitions
                || self.batch_started.elapsed() >= self.options.flush_every
                || !finished.is_empty()
            {
                self.publish_batch(&mut sender, lockstep.policy_version())?;
            }
            for done in finished.drain(..) {
                self.publish_summary(&mut sender, done)?;
            }
        }
        self.publish_batch(&mut sender, lockstep.policy_version())?;
        // The learner's last flow signal goes out before its last snapshot.
        while let Some((from, signal)) = flow.try_next() {
            if from == FlowFrom::Own {
                sender.acknowledged(&signal);
            }
        }
        self.log_status(&lockstep, false);
        let report = self.report(&sender, lockstep.steps(), training_over);
        tracing::info!(actor = %self.options.actor_id, ?report, "actor stopped");
        Ok(report)
    }

    fn report(&self, sender: &ActorSender, steps: u64, training_over: bool) -> ActorReport {
        ActorReport {
            matches: self.matches,
            steps,
            batches: self.batches,
            transitions_acknowledged: sender.transition_counts().0,
            transitions_unacknowledged: sender.transition_counts().1,
            resent: sender.resent(),
            snapshots_applied: self.snapshots_applied,
            league_members: self.league_members,
            training_over,
            steps_per_second: steps as f64 / self.started.elapsed().as_secs_f64(),
        }
    }
}
