//! tennis-transport: the Zenoh side of the system. Every process opens its session here, from the
//! same options and with multicast scouting off (`session`); actors and the evaluator follow the
//! learner's weights with one client (`weights`). The messages themselves are
//! `tennis-protocol`'s.

pub mod session;
pub mod weights;

pub use session::{
    open_session, open_session_blocking, transport_error, zenoh_config, SessionError,
    TransportError, ZenohArgs,
};
pub use weights::{LeagueClient, WeightClient};
