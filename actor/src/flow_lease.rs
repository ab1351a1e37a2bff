//! What an actor knows of the learner's flow signal, which comes two ways: on the actor's own key
//! (the pause, the window and this actor's acknowledgements) and on everyone's (the pause and the
//! window alone, after each round of own signals). It keeps the pause and window last heard, this
//! actor's acknowledgements, when a signal came, and where the actor's window counts from when
//! the learner does not know it (a new actor, or any actor after the learner restarted: a signal
//! to everyone with no own signal since the one before). The signal holds the actor back only
//! while it is fresh (`FLOW_LEASE`): if the learner goes quiet, the actor plays on, and sends
//! nothing again (nothing has a route).

use std::time::{Duration, Instant};
use tennis_protocol::{FlowControl, Header, DEFAULT_WINDOW_BATCHES, FLOW_LEASE};

#[derive(Clone, Debug)]
pub struct FlowLease {
    signal: FlowControl,
    received_at: Instant,
    /// An own signal came since the last signal to everyone.
    heard_since_roll_call: bool,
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
        FlowLease {
            signal,
            received_at: now,
            heard_since_roll_call: false,
            unheard_from: None,
            lease: FLOW_LEASE,
        }
    }

    /// A signal on `actor_id`'s own key arrived at `now`, when its next batch is `next_sequence`.
    pub fn observe_own(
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
        self.heard_since_roll_call = true;
    }

    /// A signal to everyone arrived at `now`: its pause and window hold; if no own signal came
    /// since the last one, the learner has taken nothing from this actor.
    pub fn observe_everyone(&mut self, signal: FlowControl, next_sequence: u64, now: Instant) {
        if !self.heard_since_roll_call {
            self.signal.received.clear();
            self.unheard_from.get_or_insert(next_sequence);
        }
        self.signal.paused = signal.paused;
        self.signal.window_batches = signal.window_batches;
        self.received_at = now;
        self.heard_since_roll_call = false;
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
        // What the learner sends an actor on its own key.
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
        lease.observe_own(signal(Some(9), false), "actor-1", 10, now);
        lease.observe_everyone(signal(None, false), 10, now);
        assert!(!lease.holds("actor-1", 13, now) && lease.holds("actor-1", 14, now));
        // A restarted learner knows nobody: its signal to everyone comes without an own one, and
        // the window counts from batch 20, the next one then.
        lease.observe_everyone(signal(None, false), 20, now);
        assert!(!lease.holds("actor-1", 23, now) && lease.holds("actor-1", 24, now));
        // Later rounds that still do not list it keep that start.
        lease.observe_everyone(signal(None, false), 22, now);
        assert!(!lease.holds("actor-1", 23, now));
        lease.observe_own(signal(Some(23), false), "actor-1", 24, now);
        assert!(!lease.holds("actor-1", 27, now) && lease.holds("actor-1", 28, now));
        // The next signal to everyone, after that own one, changes nothing of it.
        lease.observe_everyone(signal(None, false), 24, now);
        assert!(!lease.holds("actor-1", 27, now) && lease.holds("actor-1", 28, now));
    }

    #[test]
    fn the_pause_comes_with_the_signal_to_everyone() {
        let now = Instant::now();
        let mut lease = FlowLease::new("run", now);
        lease.observe_own(signal(Some(3), false), "actor-1", 4, now);
        lease.observe_everyone(signal(None, true), 4, now);
        assert!(lease.holds("actor-1", 4, now), "paused");
        lease.observe_everyone(signal(None, false), 4, now);
        assert!(!lease.holds("actor-1", 4, now), "lifted");
    }

    #[test]
    fn a_stale_signal_holds_nothing() {
        let now = Instant::now();
        let mut lease = FlowLease::new("run", now);
        lease.observe_own(signal(Some(0), true), "actor-1", 1, now);
        assert!(lease.holds("actor-1", 1, now), "paused");
        let later = now + FLOW_LEASE;
        assert!(!lease.is_live(later) && !lease.holds("actor-1", 1, later));
    }
}
