//! tennis-protocol: the wire format. Every message the actors, the learner and the evaluator
//! exchange, encoded as MessagePack with float arrays as compact byte blocks; validation of
//! everything received; the key expressions, namespaced by run. Nothing here depends on tch or
//! Zenoh (the session is `tennis-transport`'s).
//!
//! - `blocks`: float and byte arrays as compact MessagePack binaries;
//! - `messages`: every message, its header and the protocol version;
//! - `codec`: encoding and decoding;
//! - `keys`: run and actor ids and the key expressions built from them;
//! - `validate`: what a receiver checks before anything reaches a buffer or a schedule.

pub mod blocks;
pub mod codec;
pub mod keys;
pub mod messages;
pub mod validate;

pub use blocks::{ByteBlock, FloatBlock};
pub use codec::{decode, encode, DecodeError};
pub use keys::{valid_id, InvalidId, Keys};
pub use messages::*;
pub use validate::{receive, validate, Rejection};
