//! The flow channel, both ends. The learner's `FlowSender` sends each actor its own signal (the
//! pause, the window and that actor's acknowledgements) on the actor's own key, and a signal to
//! everyone (the pause and the window alone) on the run's flow key; the actor's `FlowInbox`
//! subscribes to both, keeping only the newest of each.

use crate::session::{transport_error, TransportError};
use crate::weights::{id_error, keys_of};
use tennis_protocol::{encode, receive, FlowControl, Keys, Message};
use zenoh::handlers::{RingChannel, RingChannelHandler};
use zenoh::pubsub::Subscriber;
use zenoh::qos::CongestionControl;
use zenoh::sample::Sample;
use zenoh::{Session, Wait};

/// Which way a flow signal came.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FlowFrom {
    /// On this actor's own key: its acknowledgements with the pause and the window.
    Own,
    /// On everyone's: the pause and the window, after a round of own signals.
    Everyone,
}

/// The learner's end: one signal at a time, to one actor or to everyone.
pub struct FlowSender {
    session: Session,
    keys: Keys,
}

impl FlowSender {
    pub fn new(session: &Session, keys: &Keys) -> FlowSender {
        FlowSender { session: session.clone(), keys: keys.clone() }
    }

    /// Sends `signal` to `actor` (its own key) or, with none, to everyone; only the `last` one
    /// waits for room where the link is congested (a dropped one is soon sent again). Returns
    /// the bytes sent.
    pub fn send(
        &self,
        actor: Option<&str>,
        signal: FlowControl,
        last: bool,
    ) -> Result<usize, TransportError> {
        let key = match actor {
            Some(actor) => self.keys.acknowledgements(actor).map_err(id_error)?,
            None => self.keys.flow(),
        };
        let bytes = encode(&Message::Flow(signal));
        let sent = bytes.len();
        let congestion = if last { CongestionControl::Block } else { CongestionControl::Drop };
        self.session
            .put(key, bytes)
            .congestion_control(congestion)
            .wait()
            .map_err(transport_error("publishing the flow signal"))?;
        Ok(sent)
    }
}

/// The actor's end: the two subscriptions the learner's flow signal comes by.
pub struct FlowInbox {
    run_id: String,
    own: Subscriber<RingChannelHandler<Sample>>,
    everyone: Subscriber<RingChannelHandler<Sample>>,
}

impl FlowInbox {
    pub fn open(
        session: &Session,
        run_id: &str,
        actor_id: &str,
    ) -> Result<FlowInbox, TransportError> {
        let keys = keys_of(run_id)?;
        let subscribe = |key: String| {
            session
                .declare_subscriber(key)
                .with(RingChannel::new(1))
                .wait()
                .map_err(transport_error("subscribing to the flow signal"))
        };
        Ok(FlowInbox {
            run_id: run_id.to_string(),
            own: subscribe(keys.acknowledgements(actor_id).map_err(id_error)?)?,
            everyone: subscribe(keys.flow())?,
        })
    }

    /// The next signal, own first (the learner sends a round's own signals before the one to
    /// everyone), if one has come; one that is rejected is logged and skipped.
    pub fn try_next(&self) -> Option<(FlowFrom, FlowControl)> {
        for (from, subscriber) in [(FlowFrom::Own, &self.own), (FlowFrom::Everyone, &self.everyone)]
        {
            if let Ok(Some(sample)) = subscriber.try_recv() {
                match receive(&sample.payload().to_bytes(), &self.run_id) {
                    Ok(Message::Flow(signal)) => return Some((from, signal)),
                    Ok(_) => {}
                    Err(rejection) => {
                        tracing::warn!(
                            reason = rejection.reason(),
                            "ignored a message: {rejection}"
                        )
                    }
                }
            }
        }
        None
    }
}
