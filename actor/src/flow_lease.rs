//! What an actor knows of the learner's flow signal: the last signal, when it came, and where the
//! actor's window counts from when the learner does not list it (a new actor, or any actor after
//! the learner restarted). The signal holds the actor back only while it is fresh (`FLOW_LEASE`):
//! if the learner goes quiet, the actor plays on, and sends nothing again (nothing has a route).

use std::time::{Duration, Instant};
use tennis_protocol::{FlowControl, Header, DEFAULT_WINDOW_BATCHES, FLOW_LEASE};

#[derive(Clone, Debug)]
pub struct FlowLease {
    signal: FlowControl,
    received_at: Instant,
    /// The actor's first batch since the learner's signals stopped listing it, if they do not.
    unheard_from: Option<u64>,
    lease: Duration,
}

impl FlowLease {
    /// Before the first signal: not paused, the default window, as if just heard.
    pub fn new(run_id: &str, now: Instant) -> FlowLease {
        let signal = FlowControl {
            header: Header::new(run_id),
            paused: false,
            received: Default::default(),
            summaries_received: Default::default(),
            window_batches: DEFAULT_WINDOW_BATCHES,
        };
        FlowLease { signal, received_at: now, unheard_from: None, lease: FLOW_LEASE }
    }

    /// A signal arrived at `now`, when `actor_id`'s next batch is `next_sequence`.
    pub fn observe(
        &mut self,
        signal: FlowControl,
        actor_id: &str,
        next_sequence: u64,
        now: Instant,
    ) {
        if signal.received.contains_key(actor_id) {
            self.unheard_from = None;
        } else {
            self.unheard_from.get_or_insert(next_sequence);
        }
        self.signal = signal;
        self.received_at = now;
    }

    /// The learner was heard within the lease.
    pub fn is_live(&self, now: Instant) -> bool {
        now.duration_since(self.received_at) < self.lease
    }

    /// The live signal holds `actor_id` back before publishing batch `next_sequence`.
    pub fn holds(&self, actor_id: &str, next_sequence: u64, now: Instant) -> bool {
        self.is_live(now)
            && self.signal.holds(actor_id, next_sequence, self.unheard_from.unwrap_or(0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn signal(taken: Option<u64>, paused: bool) -> FlowControl {
        let mut signal = FlowLease::new("run", Instant::now()).signal;
        signal.paused = paused;
        signal.received.extend(taken.map(|t| ("actor-1".to_string(), t)));
        signal
    }

    #[test]
    fn a_fresh_lease_lets_the_window_through_then_holds() {
        let now = Instant::now();
        let lease = FlowLease::new("run", now);
        assert!(lease.is_live(now));
        // Nothing taken yet: batches 0 to 3 go out, the 5th waits.
        assert!(!lease.holds("actor-1", DEFAULT_WINDOW_BATCHES - 1, now));
        assert!(lease.holds("actor-1", DEFAULT_WINDOW_BATCHES, now));
    }

    #[test]
    fn an_unlisted_actor_counts_its_window_from_where_it_was_dropped() {
        let now = Instant::now();
        let mut lease = FlowLease::new("run", now);
        lease.observe(signal(Some(9), false), "actor-1", 10, now);
        assert!(!lease.holds("actor-1", 13, now) && lease.holds("actor-1", 14, now));
        // A restarted learner lists nobody: the window counts from batch 20, the next one then.
        lease.observe(signal(None, false), "actor-1", 20, now);
        assert!(!lease.holds("actor-1", 23, now) && lease.holds("actor-1", 24, now));
        // Later signals that still do not list it keep that start.
        lease.observe(signal(None, false), "actor-1", 22, now);
        assert!(!lease.holds("actor-1", 23, now));
        lease.observe(signal(Some(23), false), "actor-1", 24, now);
        assert!(!lease.holds("actor-1", 27, now) && lease.holds("actor-1", 28, now));
    }

    #[test]
    fn a_stale_signal_holds_nothing() {
        let now = Instant::now();
        let mut lease = FlowLease::new("run", now);
        lease.observe(signal(Some(0), true), "actor-1", 1, now);
        assert!(lease.holds("actor-1", 1, now), "paused");
        let later = now + FLOW_LEASE;
        assert!(!lease.is_live(later) && !lease.holds("actor-1", 1, later));
    }
}
