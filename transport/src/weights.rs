//! The weights client of actors and evaluators (Acme's variable client): the newest snapshot by
//! query (for late joiners) and by subscription.

use crate::session::{transport_error, TransportError};
use std::time::Duration;
use tennis_protocol::{receive, Keys, Message, WeightSnapshot};
use zenoh::handlers::{RingChannel, RingChannelHandler};
use zenoh::pubsub::Subscriber;
use zenoh::sample::Sample;
use zenoh::{Session, Wait};

/// How long one query for the weights waits for answers.
const QUERY_TIMEOUT: Duration = Duration::from_millis(500);

/// Follows a run's weights: only the newest snapshot is kept; what fails validation is logged and
/// skipped.
pub struct WeightClient {
    session: Session,
    keys: Keys,
    run_id: String,
    latest: Subscriber<RingChannelHandler<Sample>>,
}

impl WeightClient {
    pub fn new(session: &Session, run_id: &str) -> Result<WeightClient, TransportError> {
        let keys = Keys::new(run_id)
            .map_err(|e| TransportError { what: "the run id", message: e.to_string() })?;
        let latest = session
            .declare_subscriber(keys.weights())
            .with(RingChannel::new(1))
            .wait()
            .map_err(transport_error("subscribing to the weights"))?;
        Ok(WeightClient { session: session.clone(), keys, run_id: run_id.to_string(), latest })
    }

    fn decode(&self, sample: &Sample) -> Option<WeightSnapshot> {
        match receive(&sample.payload().to_bytes(), &self.run_id) {
            Ok(Message::Weights(snapshot)) => Some(snapshot),
            Ok(_) => None,
            Err(rejection) => {
                tracing::warn!(reason = rejection.reason(), "ignored weights: {rejection}");
                None
            }
        }
    }

    /// Asks for the newest snapshot (the learner keeps it for late joiners); none if nobody
    /// answers within half a second.
    pub fn query(&self) -> Result<Option<WeightSnapshot>, TransportError> {
        let replies = self
            .session
            .get(self.keys.weights())
            .timeout(QUERY_TIMEOUT)
            .wait()
            .map_err(transport_error("querying the weights"))?;
        let mut newest: Option<WeightSnapshot> = None;
        while let Ok(reply) = replies.recv() {
            if let Some(snapshot) = reply.result().ok().and_then(|s| self.decode(s)) {
                if newest.as_ref().is_none_or(|n| snapshot.version >= n.version) {
                    newest = Some(snapshot);
                }
            }
        }
        Ok(newest)
    }

    /// The newest snapshot published since the last call, if any.
    pub fn try_newest(&self) -> Option<WeightSnapshot> {
        let sample = self.latest.try_recv().ok().flatten()?;
        self.decode(&sample)
    }
}
