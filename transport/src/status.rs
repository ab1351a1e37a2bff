//! The learner's status on the wire: what it has received, paid and kept, put on the run's status
//! key every few seconds for whoever follows the run (the tests' observer, an operator).

use crate::session::{transport_error, TransportError};
use tennis_protocol::{encode, Keys, LearnerStatus, Message};
use zenoh::{Session, Wait};

/// The learner's end.
pub struct StatusSender {
    session: Session,
    key: String,
}

impl StatusSender {
    pub fn new(session: &Session, keys: &Keys) -> StatusSender {
        StatusSender { session: session.clone(), key: keys.learner_status() }
    }

    pub fn send(&self, status: LearnerStatus) -> Result<(), TransportError> {
        self.session
            .put(&self.key, encode(&Message::LearnerStatus(status)))
            .wait()
            .map_err(transport_error("publishing the status"))
    }
}
