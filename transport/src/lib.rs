//! tennis-transport: the Zenoh side of the system. Every process opens its session here, from the
//! same options and with multicast scouting off (`session`); the learner serves its weights and
//! its league, and actors and the evaluator follow them, through `weights`; the learner's flow
//! signal reaches each actor through `flow`, and each actor's transitions and summaries reach the
//! learner exactly once through `deliver` (with what is not yet acknowledged in `outbox`); its
//! status line goes out through `status`. The messages themselves are `tennis-protocol`'s.

pub mod deliver;
pub mod flow;
pub mod outbox;
pub mod session;
pub mod status;
pub mod weights;

pub use deliver::{ActorSender, LearnerInbox};
pub use flow::{FlowFrom, FlowInbox, FlowSender};
pub use outbox::{Outbox, OUTBOX_LIMIT, RESEND_AFTER};
pub use session::{
    open_session, open_session_blocking, transport_error, zenoh_config, SessionError,
    TransportError, ZenohArgs,
};
pub use status::StatusSender;
pub use weights::{LeagueClient, LeagueServer, WeightClient, WeightServer};
