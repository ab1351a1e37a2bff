//! tennis-protocol: every message the actors, the learner and the evaluator exchange, encoded as
//! MessagePack with float arrays as compact byte blocks; validation of everything received; the
//! key expressions, namespaced by run; and the Zenoh session every process opens from the same
//! options, and the shutdown signal they all obey. Nothing here depends on tch.

pub mod blocks;
pub mod codec;
pub mod keys;
pub mod messages;
pub mod process;
pub mod session;
pub mod validate;

pub use blocks::{ByteBlock, FloatBlock};
pub use codec::{decode, encode, DecodeError};
pub use keys::{parse_id, parse_skill, valid_id, InvalidId, Keys};
pub use messages::*;
pub use process::{init_logs, init_logs_filtered, Shutdown};
pub use session::{
    exit_bad_input, open_session, open_session_blocking, transport_error, zenoh_config,
    SessionError, TransportError, ZenohArgs,
};
pub use validate::{receive, validate, Rejection};
