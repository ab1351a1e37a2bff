//! TensorBoard event files, written directly: TFRecord framing (length, masked CRC-32C, payload,
//! masked CRC-32C) around hand-encoded `Event` protocol buffers holding scalar summaries. No
//! maintained Rust crate writes them without a protobuf toolchain, and the format is small.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::time::{SystemTime, UNIX_EPOCH};

/// CRC-32C (Castagnoli), bitwise table-driven.
fn crc32c(bytes: &[u8]) -> u32 {
    const TABLE: [u32; 256] = {
        let mut table = [0u32; 256];
        let mut i = 0;
        while i < 256 {
            let mut crc = i as u32;
            let mut bit = 0;
            while bit < 8 {
                crc = if crc & 1 == 1 { (crc >> 1) ^ 0x82f6_3b78 } else { crc >> 1 };
                bit += 1;
            }
            table[i] = crc;
            i += 1;
        }
        table
    };
    let mut crc = !0u32;
    for &b in bytes {
        crc = TABLE[((crc ^ u32::from(b)) & 0xff) as usize] ^ (crc >> 8);
    }
    !crc
}

fn masked_crc(bytes: &[u8]) -> u32 {
    let crc = crc32c(bytes);
    (crc.rotate_right(15)).wrapping_add(0xa282_ead8)
}

fn varint(mut value: u64, out: &mut Vec<u8>) {
    while value >= 0x80 {
        out.push((value as u8) | 0x80);
        value >>= 7;
    }
    out.push(value as u8);
}

fn length_delimited(field: u32, payload: &[u8], out: &mut Vec<u8>) {
    varint(u64::from(field << 3 | 2), out);
    varint(payload.len() as u64, out);
    out.extend_from_slice(payload);
}

/// `Event { wall_time = 1 (double), step = 2 (int64), file_version = 3 | summary = 5 }`.
fn event(wall_time: f64, step: i64, body: impl FnOnce(&mut Vec<u8>)) -> Vec<u8> {
    let mut out = Vec::with_capacity(64);
    out.push(1 << 3 | 1);
    out.extend_from_slice(&wall_time.to_le_bytes());
    out.push(2 << 3);
    varint(step as u64, &mut out);
    body(&mut out);
    out
}

/// `Summary { value = 1 { tag = 1, simple_value = 2 (float) } }`.
fn scalar_summary(tag: &str, value: f32) -> Vec<u8> {
    let mut entry = Vec::with_capacity(tag.len() + 8);
    length_delimited(1, tag.as_bytes(), &mut entry);
    entry.push(2 << 3 | 5);
    entry.extend_from_slice(&value.to_le_bytes());
    let mut summary = Vec::with_capacity(entry.len() + 2);
    length_delimited(1, &entry, &mut summary);
    summary
}

fn now() -> f64 {
    SystemTime::now().duration_since(UNIX_EPOCH).map(|d| d.as_secs_f64()).unwrap_or(0.0)
}

pub struct EventWriter {
    path: PathBuf,
    file: BufWriter<File>,
}

impl EventWriter {
    /// Creates `events.out.tfevents.<seconds>.<label>` in `directory`.
    pub fn create(directory: &Path, label: &str) -> std::io::Result<EventWriter> {
        std::fs::create_dir_all(directory)?;
        let path = directory.join(format!("events.out.tfevents.{}.{label}", now() as u64));
        let mut writer = EventWriter { file: BufWriter::new(File::create(&path)?), path };
        writer.record(&event(now(), 0, |out| length_delimited(3, b"brain.Event:2", out)))?;
        Ok(writer)
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    fn record(&mut self, payload: &[u8]) -> std::io::Result<()> {
        let length = (payload.len() as u64).to_le_bytes();
        self.file.write_all(&length)?;
        self.file.write_all(&masked_crc(&length).to_le_bytes())?;
        self.file.write_all(payload)?;
        self.file.write_all(&masked_crc(payload).to_le_bytes())
    }

    pub fn scalar(&mut self, tag: &str, step: i64, value: f64) -> std::io::Result<()> {
        let summary = scalar_summary(tag, value as f32);
        self.record(&event(now(), step, |out| length_delimited(5, &summary, out)))
    }

    pub fn flush(&mut self) -> std::io::Result<()> {
        self.file.flush()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crc32c_reference_value() {
        assert_eq!(crc32c(b"123456789"), 0xe306_9283);
        assert_eq!(crc32c(b""), 0);
    }

    /// Reads the records back with an independent decoder: framing, checksums and the fields.
    #[test]
    fn records_decode() {
        let dir = std::env::temp_dir().join(format!("tennis-tb-{}", std::process::id()));
        let mut writer = EventWriter::create(&dir, "test").unwrap();
        writer.scalar("charts/epsilon", 42, 0.5).unwrap();
        writer.flush().unwrap();
        let bytes = std::fs::read(writer.path()).unwrap();
        let mut records = Vec::new();
        let mut at = 0;
        while at < bytes.len() {
            let length = u64::from_le_bytes(bytes[at..at + 8].try_into().unwrap()) as usize;
            assert_eq!(
                u32::from_le_bytes(bytes[at + 8..at + 12].try_into().unwrap()),
                masked_crc(&bytes[at..at + 8])
            );
            let payload = &bytes[at + 12..at + 12 + length];
            let crc =
                u32::from_le_bytes(bytes[at + 12 + length..at + 16 + length].try_into().unwrap());
            assert_eq!(crc, masked_crc(payload));
            records.push(payload.to_vec());
            at += 16 + length;
        }
        assert_eq!(records.len(), 2);
        assert!(records[0].windows(13).any(|w| w == b"brain.Event:2"));
        let scalar = &records[1];
        assert_eq!(scalar[9], 2 << 3);
        assert_eq!(scalar[10], 42, "step");
        assert!(scalar.windows(14).any(|w| w == b"charts/epsilon"));
        let value = f32::from_le_bytes(scalar[scalar.len() - 4..].try_into().unwrap());
        assert_eq!(value, 0.5);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
