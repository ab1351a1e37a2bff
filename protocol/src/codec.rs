//! The wire form of a message: its MessagePack encoding behind a CRC-32 of those bytes, and
//! decoding that returns an error on any input, never a panic. The checksum catches a damaged
//! message even where its bytes would still decode (docs/reliability.md: a cut link once delivered
//! bytes that were no message as sent).

use crate::messages::Message;
use thiserror::Error;

/// Bytes of the checksum in front of every message.
const CHECKSUM_BYTES: usize = 4;

#[derive(Debug, Error, PartialEq)]
pub enum DecodeError {
    /// The bytes are not the ones that were sent: their checksum does not match.
    #[error("corrupt message: {0}")]
    Corrupt(String),
    /// The checksum matches but the bytes are no message of this protocol.
    #[error("undecodable message: {0}")]
    Undecodable(String),
}

pub fn encode(message: &Message) -> Vec<u8> {
    let mut bytes = vec![0; CHECKSUM_BYTES];
    rmp_serde::encode::write_named(&mut bytes, message).expect("messages always serialise");
    let checksum = crc32fast::hash(&bytes[CHECKSUM_BYTES..]);
    bytes[..CHECKSUM_BYTES].copy_from_slice(&checksum.to_le_bytes());
    bytes
}

pub fn decode(bytes: &[u8]) -> Result<Message, DecodeError> {
    if bytes.len() < CHECKSUM_BYTES {
        return Err(DecodeError::Corrupt(format!(
            "{} bytes, shorter than a checksum",
            bytes.len()
        )));
    }
    let (checksum, body) = bytes.split_at(CHECKSUM_BYTES);
    let expected = u32::from_le_bytes(checksum.try_into().expect("four bytes"));
    let found = crc32fast::hash(body);
    if found != expected {
        return Err(DecodeError::Corrupt(format!(
            "checksum {found:08x} over {} bytes, sent as {expected:08x}",
            body.len()
        )));
    }
    rmp_serde::from_slice(body).map_err(|e| DecodeError::Undecodable(e.to_string()))
}
