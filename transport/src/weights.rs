//! The weights client of actors and evaluators (Acme's variable client): the newest snapshot by
//! query (for late joiners) and by subscription; and the league client of self-playing actors:
//! every league member, those published before it joined by query, the others as they come.

use crate::session::{transport_error, TransportError};
use std::time::Duration;
use tennis_protocol::{receive, Keys, Message, WeightSnapshot, MAX_LEAGUE};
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

fn keys_of(run_id: &str) -> Result<Keys, TransportError> {
    Keys::new(run_id).map_err(|e| TransportError { what: "the run id", message: e.to_string() })
}

/// A snapshot of this run from a sample; what fails validation is logged and skipped.
fn decode(sample: &Sample, run_id: &str) -> Option<WeightSnapshot> {
    match receive(&sample.payload().to_bytes(), run_id) {
        Ok(Message::Weights(snapshot)) => Some(snapshot),
        Ok(_) => None,
        Err(rejection) => {
            tracing::warn!(reason = rejection.reason(), "ignored weights: {rejection}");
            None
        }
    }
}

/// Every snapshot that answers a query on `key` within half a second.
fn query_all(
    session: &Session,
    key: String,
    run_id: &str,
) -> Result<Vec<WeightSnapshot>, TransportError> {
    let replies = session
        .get(key)
        .timeout(QUERY_TIMEOUT)
        .wait()
        .map_err(transport_error("querying the weights"))?;
    let mut snapshots = Vec::new();
    while let Ok(reply) = replies.recv() {
        snapshots.extend(reply.result().ok().and_then(|s| decode(s, run_id)));
    }
    Ok(snapshots)
}

impl WeightClient {
    pub fn new(session: &Session, run_id: &str) -> Result<WeightClient, TransportError> {
        let keys = keys_of(run_id)?;
        let latest = session
            .declare_subscriber(keys.weights())
            .with(RingChannel::new(1))
            .wait()
            .map_err(transport_error("subscribing to the weights"))?;
        Ok(WeightClient { session: session.clone(), keys, run_id: run_id.to_string(), latest })
    }

    /// Asks for the newest snapshot (the learner keeps it for late joiners); none if nobody
    /// answers within half a second.
    pub fn query(&self) -> Result<Option<WeightSnapshot>, TransportError> {
        let snapshots = query_all(&self.session, self.keys.weights(), &self.run_id)?;
        Ok(snapshots.into_iter().max_by_key(|s| s.version))
    }

    /// The newest snapshot published since the last call, if any.
    pub fn try_newest(&self) -> Option<WeightSnapshot> {
        let sample = self.latest.try_recv().ok().flatten()?;
        decode(&sample, &self.run_id)
    }
}

/// Follows a run's league (self-play): each member once, oldest first.
pub struct LeagueClient {
    run_id: String,
    members: Subscriber<RingChannelHandler<Sample>>,
    /// Versions already given out.
    seen: std::collections::BTreeSet<u64>,
    /// Members the first query found, not yet given out.
    pending: Vec<WeightSnapshot>,
}

impl LeagueClient {
    /// Subscribes to the league, then asks for the members published before.
    pub fn new(session: &Session, run_id: &str) -> Result<LeagueClient, TransportError> {
        let keys = keys_of(run_id)?;
        let members = session
            .declare_subscriber(keys.league())
            .with(RingChannel::new(MAX_LEAGUE))
            .wait()
            .map_err(transport_error("subscribing to the league"))?;
        let mut pending = query_all(session, keys.league(), run_id)?;
        pending.sort_by_key(|s| std::cmp::Reverse(s.version));
        Ok(LeagueClient { run_id: run_id.to_string(), members, seen: Default::default(), pending })
    }

    /// The next member not given out yet, if any (the queried ones first, oldest first).
    pub fn try_next(&mut self) -> Option<WeightSnapshot> {
        loop {
            let member = match self.pending.pop() {
                Some(member) => member,
                None => decode(&self.members.try_recv().ok().flatten()?, &self.run_id)?,
            };
            if self.seen.insert(member.version) {
                return Some(member);
            }
        }
    }
}
