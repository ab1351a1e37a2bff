//! Transitions and match summaries, both ends. The actor's `ActorSender` sends each kind on the
//! actor's own key through a publisher that waits for room (blocking congestion control), keeps
//! each message in that kind's `Outbox` until the learner's flow signal acknowledges it, and sends
//! it again while acknowledgements stall (what makes delivery exactly once with the learner's
//! `Admission`); the learner's `LearnerInbox` queues what every actor sent.

use crate::outbox::Outbox;
use crate::session::{transport_error, TransportError};
use crate::weights::{id_error, keys_of};
use std::time::Duration;
use tennis_protocol::{encode, FlowControl, MatchSummary, Message, TransitionBatch};
use zenoh::handlers::FifoChannelHandler;
use zenoh::pubsub::{Publisher, Subscriber};
use zenoh::qos::CongestionControl;
use zenoh::sample::Sample;
use zenoh::{Session, Wait};

/// One kind of message: its publisher and what it has not seen acknowledged.
struct Channel {
    publisher: Publisher<'static>,
    outbox: Outbox,
}

impl Channel {
    fn open(session: &Session, key: String) -> Result<Channel, TransportError> {
        let publisher = session
            .declare_publisher(key)
            .congestion_control(CongestionControl::Block)
            .wait()
            .map_err(transport_error("declaring a publisher"))?;
        Ok(Channel { publisher, outbox: Outbox::default() })
    }

    fn send(&mut self, sequence: u64, count: u64, bytes: Vec<u8>) -> Result<(), TransportError> {
        self.publisher.put(bytes.clone()).wait().map_err(transport_error("publishing"))?;
        self.outbox.keep(sequence, count, bytes);
        Ok(())
    }

    fn resend_due(&mut self) -> Result<(), TransportError> {
        for bytes in self.outbox.due() {
            self.publisher.put(bytes.to_vec()).wait().map_err(transport_error("sending again"))?;
        }
        Ok(())
    }
}

/// An actor's transitions and summaries on their way to the learner.
pub struct ActorSender {
    actor_id: String,
    transitions: Channel,
    summaries: Channel,
}

impl ActorSender {
    pub fn open(
        session: &Session,
        run_id: &str,
        actor_id: &str,
    ) -> Result<ActorSender, TransportError> {
        let keys = keys_of(run_id)?;
        Ok(ActorSender {
            actor_id: actor_id.to_string(),
            transitions: Channel::open(session, keys.transitions(actor_id).map_err(id_error)?)?,
            summaries: Channel::open(session, keys.summaries(actor_id).map_err(id_error)?)?,
        })
    }

    /// Publishes a batch and keeps it until acknowledged.
    pub fn send_transitions(&mut self, batch: TransitionBatch) -> Result<(), TransportError> {
        let (sequence, count) = (batch.sequence, batch.len() as u64);
        self.transitions.send(sequence, count, encode(&Message::Transitions(batch)))
    }

    /// Publishes a match's summary and keeps it until acknowledged.
    pub fn send_summary(&mut self, summary: MatchSummary) -> Result<(), TransportError> {
        let sequence = summary.sequence;
        self.summaries.send(sequence, 1, encode(&Message::Summary(summary)))
    }

    /// What the learner's flow signal acknowledges of this actor's messages.
    pub fn acknowledged(&mut self, signal: &FlowControl) {
        if let Some(&last) = signal.received.get(&self.actor_id) {
            self.transitions.outbox.acknowledge(last);
        }
        if let Some(&last) = signal.summaries_received.get(&self.actor_id) {
            self.summaries.outbox.acknowledge(last);
        }
    }

    /// Sends again, oldest first, what has waited too long for an acknowledgement.
    pub fn resend_due(&mut self) -> Result<(), TransportError> {
        self.transitions.resend_due()?;
        self.summaries.resend_due()
    }

    /// Whether either kind holds as many unacknowledged messages as it may (`OUTBOX_LIMIT`).
    pub fn full(&self) -> bool {
        self.transitions.outbox.full() || self.summaries.outbox.full()
    }

    /// Transitions acknowledged and still waiting.
    pub fn transition_counts(&self) -> (u64, u64) {
        self.transitions.outbox.counts()
    }

    /// Messages of both kinds sent again so far.
    pub fn resent(&self) -> u64 {
        self.transitions.outbox.resent() + self.summaries.outbox.resent()
    }
}

/// The learner's receiving end: every actor's transitions and summaries, each kind in the order
/// it came (an unbounded queue: the learner drains it every round).
pub struct LearnerInbox {
    transitions: Subscriber<FifoChannelHandler<Sample>>,
    summaries: Subscriber<FifoChannelHandler<Sample>>,
}

impl LearnerInbox {
    pub fn open(session: &Session, run_id: &str) -> Result<LearnerInbox, TransportError> {
        let keys = keys_of(run_id)?;
        let subscribe = |key: String, what: &'static str| {
            session.declare_subscriber(key).wait().map_err(transport_error(what))
        };
        Ok(LearnerInbox {
            transitions: subscribe(keys.all_transitions(), "subscribing to transitions")?,
            summaries: subscribe(keys.all_summaries(), "subscribing to summaries")?,
        })
    }

    /// The next transition batch that has come, if any.
    pub fn try_transitions(&self) -> Option<Sample> {
        self.transitions.try_recv().ok().flatten()
    }

    /// The next transition batch, waiting at most `timeout` for one.
    pub fn transitions_within(&self, timeout: Duration) -> Option<Sample> {
        self.transitions.recv_timeout(timeout).ok().flatten()
    }

    /// The next match summary that has come, if any.
    pub fn try_summary(&self) -> Option<Sample> {
        self.summaries.try_recv().ok().flatten()
    }

    /// Stops both subscriptions (what comes after is not queued).
    pub fn close(self) -> Result<(), TransportError> {
        for subscriber in [self.transitions, self.summaries] {
            subscriber.undeclare().wait().map_err(transport_error("undeclaring"))?;
        }
        Ok(())
    }
}
