//! What an actor has sent and the learner has not yet acknowledged, per kind of message (transition
//! batches, match summaries): kept until the learner's flow signal says it was taken in, and sent
//! again, oldest first, while acknowledgements stall. Zenoh drops what is published while no
//! route to the learner exists (a link down past its lease, a learner restarting), so this is
//! what makes delivery exactly once: the learner drops what it already took
//! (`tennis_protocol::Admission`).

use std::collections::VecDeque;
use std::time::{Duration, Instant};

/// Unacknowledged messages are sent again once no acknowledgement has come for this long (by an
/// actor that hears from the learner).
pub const RESEND_AFTER: Duration = Duration::from_secs(1);
/// An actor holds (plays no further) while this many of its messages of one kind wait for an
/// acknowledgement: the memory an outage can take is bounded.
pub const OUTBOX_LIMIT: usize = 256;

/// One kind's messages not yet acknowledged, with the transitions each holds.
pub struct Outbox {
    unacked: VecDeque<Sent>,
    /// Transitions (or matches) in messages acknowledged so far.
    acknowledged: u64,
    /// When the acknowledgement last moved on, or the messages were last sent again.
    progress: Instant,
    resent: u64,
}

struct Sent {
    sequence: u64,
    count: u64,
    bytes: Vec<u8>,
}

impl Default for Outbox {
    fn default() -> Outbox {
        Outbox { unacked: VecDeque::new(), acknowledged: 0, progress: Instant::now(), resent: 0 }
    }
}

impl Outbox {
    /// Keeps a message just published (`count`: the transitions or matches it carries).
    pub fn keep(&mut self, sequence: u64, count: u64, bytes: Vec<u8>) {
        if self.unacked.is_empty() {
            self.progress = Instant::now();
        }
        self.unacked.push_back(Sent { sequence, count, bytes });
    }

    /// The learner has taken in every message up to `last`.
    pub fn acknowledge(&mut self, last: u64) {
        let before = self.unacked.len();
        while self.unacked.front().is_some_and(|sent| sent.sequence <= last) {
            let sent = self.unacked.pop_front().expect("a front message");
            self.acknowledged += sent.count;
        }
        if self.unacked.len() < before {
            self.progress = Instant::now();
        }
    }

    /// The messages to send again, oldest first, if acknowledgements have stalled.
    pub fn due(&mut self) -> impl Iterator<Item = &[u8]> {
        let due = !self.unacked.is_empty() && self.progress.elapsed() >= RESEND_AFTER;
        if due {
            self.progress = Instant::now();
            self.resent += self.unacked.len() as u64;
        }
        self.unacked.iter().filter(move |_| due).map(|sent| sent.bytes.as_slice())
    }

    pub fn full(&self) -> bool {
        self.unacked.len() >= OUTBOX_LIMIT
    }

    /// Transitions (or matches) acknowledged, and still waiting.
    pub fn counts(&self) -> (u64, u64) {
        (self.acknowledged, self.unacked.iter().map(|sent| sent.count).sum())
    }

    /// Messages sent again so far.
    pub fn resent(&self) -> u64 {
        self.resent
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_wait_until_acknowledged_and_are_sent_again_when_acknowledgements_stall() {
        let mut outbox = Outbox::default();
        for sequence in 4..8 {
            outbox.keep(sequence, 10 + sequence, vec![sequence as u8]);
        }
        assert_eq!(outbox.due().count(), 0, "nothing is due before RESEND_AFTER");
        outbox.acknowledge(5);
        assert_eq!(outbox.counts(), (14 + 15, 16 + 17));
        outbox.progress -= RESEND_AFTER;
        let again: Vec<Vec<u8>> = outbox.due().map(<[u8]>::to_vec).collect();
        assert_eq!(again, [vec![6], vec![7]], "the unacknowledged ones, oldest first");
        assert_eq!(outbox.resent(), 2);
        assert_eq!(outbox.due().count(), 0, "and not again at once");
        outbox.acknowledge(3);
        assert_eq!(outbox.counts(), (29, 33), "an old acknowledgement changes nothing");
        outbox.acknowledge(7);
        assert_eq!(outbox.counts(), (29 + 33, 0));
        assert!(!outbox.full());
    }
}
