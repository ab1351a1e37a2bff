//! The weights channel, both ends. The learner's: `WeightServer` publishes each snapshot and keeps
//! the newest for late joiners' queries; `LeagueServer` publishes each league member (self-play)
//! on its own key and keeps the newest few for queries. The followers': `WeightClient` (Acme's
//! variable client: the newest snapshot by query and by subscription) for actors and evaluators,
//! and `LeagueClient` for self-playing actors: every league member, those published before it
//! joined by query, the others as they come.

use crate::session::{transport_error, TransportError};
use std::collections::VecDeque;
use std::sync::{Arc, Mutex};
use std::time::Duration;
use tennis_protocol::{encode, receive, Keys, Message, WeightSnapshot, MAX_LEAGUE};
use zenoh::bytes::ZBytes;
use zenoh::handlers::{RingChannel, RingChannelHandler};
use zenoh::pubsub::Subscriber;
use zenoh::qos::CongestionControl;
use zenoh::query::Queryable;
use zenoh::sample::Sample;
use zenoh::{Session, Wait};

/// How long one query for the weights waits for answers (a follower that got none asks again).
const QUERY_TIMEOUT: Duration = Duration::from_millis(500);
/// How long a joining actor's one query for the league waits: it is not asked again, and under
/// load, through a secure router, half a second was seen to pass before the members came (the
/// query ends as soon as the learner has answered, so a long wait costs only where none does).
const LEAGUE_QUERY_TIMEOUT: Duration = Duration::from_secs(5);

/// Follows a run's weights: only the newest snapshot is kept; what fails validation is logged and
/// skipped.
pub struct WeightClient {
    session: Session,
    keys: Keys,
    run_id: String,
    latest: Subscriber<RingChannelHandler<Sample>>,
}

/// An actor id a key cannot be made of.
pub(crate) fn id_error(e: impl std::fmt::Display) -> TransportError {
    TransportError { what: "an actor id", message: e.to_string() }
}

pub(crate) fn keys_of(run_id: &str) -> Result<Keys, TransportError> {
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

/// Every snapshot that answers a query on `key` within `timeout`.
fn query_all(
    session: &Session,
    key: String,
    run_id: &str,
    timeout: Duration,
) -> Result<Vec<WeightSnapshot>, TransportError> {
    let replies = session
        .get(key)
        .timeout(timeout)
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
        let snapshots = query_all(&self.session, self.keys.weights(), &self.run_id, QUERY_TIMEOUT)?;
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
        let mut pending = query_all(session, keys.league(), run_id, LEAGUE_QUERY_TIMEOUT)?;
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

/// Encoded snapshots kept for queries, oldest first, each as (key, bytes); shared with the
/// queryable's callback.
type Kept = Arc<Mutex<VecDeque<(String, ZBytes)>>>;

/// Answers every query on `key` with what `kept` holds then, each reply on its own key.
fn declare_kept_queryable(
    session: &Session,
    key: String,
    kept: &Kept,
    what: &'static str,
) -> Result<Queryable<()>, TransportError> {
    let kept = kept.clone();
    session
        .declare_queryable(key)
        .callback(move |query| {
            for (key, bytes) in kept.lock().expect("kept snapshots").iter() {
                if let Err(e) = query.reply(key.clone(), bytes.clone()).wait() {
                    tracing::warn!("answering {what}: {e}");
                }
            }
        })
        .wait()
        .map_err(transport_error(what))
}

/// Keeps `bytes` under `key` as the newest of at most `size`, then publishes them; only a publish
/// that must not drop (`block`) waits for room.
fn keep_and_put(
    session: &Session,
    kept: &Kept,
    size: usize,
    (key, bytes): (String, ZBytes),
    block: bool,
    what: &'static str,
) -> Result<(), TransportError> {
    {
        let mut kept = kept.lock().expect("kept snapshots");
        kept.push_back((key.clone(), bytes.clone()));
        while kept.len() > size {
            kept.pop_front();
        }
    }
    let congestion = if block { CongestionControl::Block } else { CongestionControl::Drop };
    session.put(key, bytes).congestion_control(congestion).wait().map_err(transport_error(what))
}

/// The learner's end of the weights: each snapshot published on the run's weights key, the newest
/// answered to queries (late joiners) while the server lives.
pub struct WeightServer {
    session: Session,
    keys: Keys,
    newest: Kept,
    _queryable: Queryable<()>,
}

impl WeightServer {
    pub fn new(session: &Session, keys: &Keys) -> Result<WeightServer, TransportError> {
        let newest = Kept::default();
        let queryable =
            declare_kept_queryable(session, keys.weights(), &newest, "a weights query")?;
        Ok(WeightServer {
            session: session.clone(),
            keys: keys.clone(),
            newest,
            _queryable: queryable,
        })
    }

    /// Publishes a snapshot and keeps it as the newest; "latest wins", so only the `last` one
    /// waits for room where the link is congested. Returns the bytes sent.
    pub fn publish(&self, snapshot: WeightSnapshot, last: bool) -> Result<usize, TransportError> {
        let bytes = encode(&Message::Weights(snapshot));
        let sent = bytes.len();
        let entry = (self.keys.weights(), ZBytes::from(bytes));
        keep_and_put(&self.session, &self.newest, 1, entry, last, "publishing weights")?;
        Ok(sent)
    }
}

/// The learner's end of the league (self-play): each member published on its own key, the newest
/// `size` answered to queries on the league's key while the server lives.
pub struct LeagueServer {
    session: Session,
    keys: Keys,
    size: usize,
    members: Kept,
    _queryable: Queryable<()>,
}

impl LeagueServer {
    pub fn new(
        session: &Session,
        keys: &Keys,
        size: usize,
    ) -> Result<LeagueServer, TransportError> {
        let members = Kept::default();
        let queryable = declare_kept_queryable(session, keys.league(), &members, "a league query")?;
        Ok(LeagueServer {
            session: session.clone(),
            keys: keys.clone(),
            size,
            members,
            _queryable: queryable,
        })
    }

    /// Publishes a member (never dropped) and keeps it, the oldest going once `size` are kept.
    pub fn publish(&self, member: WeightSnapshot) -> Result<(), TransportError> {
        let key = self.keys.league_member(member.version);
        let entry = (key, ZBytes::from(encode(&Message::Weights(member))));
        keep_and_put(
            &self.session,
            &self.members,
            self.size,
            entry,
            true,
            "publishing a league member",
        )
    }
}
