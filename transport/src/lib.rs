//! tennis-transport: the Zenoh side of the system. Every process opens its session here, from the
//! same options and with multicast scouting off (`session`); the learner serves its weights and
//! its league, and actors and the evaluator follow them, through `weights`; the learner's flow
//! signal reaches each actor through `flow`. The messages themselves are
//! `tennis-protocol`'s.

pub mod flow;
pub mod session;
pub mod weights;

pub use flow::{FlowFrom, FlowInbox, FlowSender};
pub use session::{
    open_session, open_session_blocking, transport_error, zenoh_config, SessionError,
    TransportError, ZenohArgs,
};
pub use weights::{LeagueClient, LeagueServer, WeightClient, WeightServer};
