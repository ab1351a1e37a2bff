//! MessagePack encoding, and decoding that returns an error on any input, never a panic.

use crate::messages::Message;
use thiserror::Error;

#[derive(Debug, Error)]
#[error("undecodable message: {0}")]
pub struct DecodeError(String);

pub fn encode(message: &Message) -> Vec<u8> {
    rmp_serde::to_vec_named(message).expect("messages always serialise")
}

pub fn decode(bytes: &[u8]) -> Result<Message, DecodeError> {
    rmp_serde::from_slice(bytes).map_err(|e| DecodeError(e.to_string()))
}
