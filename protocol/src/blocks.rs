//! Arrays on the wire as compact byte blocks (MessagePack `bin`), not one element at a time:
//! floats as little-endian f32, flags and small integers as bytes.

use serde::de::{Deserializer, Error, Visitor};
use serde::ser::Serializer;
use serde::{Deserialize, Serialize};
use std::fmt;

/// A block of f32 values, little-endian on the wire.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FloatBlock(pub Vec<f32>);

/// A block of bytes.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct ByteBlock(pub Vec<u8>);

struct BytesVisitor;

impl<'de> Visitor<'de> for BytesVisitor {
    type Value = Vec<u8>;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a byte block")
    }

    fn visit_bytes<E: Error>(self, v: &[u8]) -> Result<Vec<u8>, E> {
        Ok(v.to_vec())
    }

    fn visit_byte_buf<E: Error>(self, v: Vec<u8>) -> Result<Vec<u8>, E> {
        Ok(v)
    }
}

impl Serialize for ByteBlock {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_bytes(&self.0)
    }
}

impl<'de> Deserialize<'de> for ByteBlock {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<ByteBlock, D::Error> {
        deserializer.deserialize_bytes(BytesVisitor).map(ByteBlock)
    }
}

impl Serialize for FloatBlock {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let bytes: Vec<u8> = self.0.iter().flat_map(|v| v.to_le_bytes()).collect();
        serializer.serialize_bytes(&bytes)
    }
}

impl<'de> Deserialize<'de> for FloatBlock {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<FloatBlock, D::Error> {
        let bytes = deserializer.deserialize_bytes(BytesVisitor)?;
        if bytes.len() % 4 != 0 {
            return Err(D::Error::custom(format!("a float block of {} bytes", bytes.len())));
        }
        let values =
            bytes.chunks_exact(4).map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect();
        Ok(FloatBlock(values))
    }
}
