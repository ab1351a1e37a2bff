//! JSON-lines files: an appender (one serialised value per line, flushed line by line so a reader,
//! or a crash, never sees half a line) and the one reader, whose errors name the line.

use anyhow::Context;
use serde::de::DeserializeOwned;
use serde::Serialize;
use std::fs::{File, OpenOptions};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

pub struct JsonLines {
    path: PathBuf,
    file: BufWriter<File>,
}

impl JsonLines {
    /// Opens `path` for appending, creating it if needed.
    pub fn append(path: &Path) -> anyhow::Result<JsonLines> {
        let file = OpenOptions::new()
            .create(true)
            .append(true)
            .open(path)
            .with_context(|| format!("opening {}", path.display()))?;
        Ok(JsonLines { path: path.to_path_buf(), file: BufWriter::new(file) })
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Writes one value as one line and flushes it.
    pub fn write(&mut self, value: &impl Serialize) -> anyhow::Result<()> {
        serde_json::to_writer(&mut self.file, value)?;
        self.file.write_all(b"\n")?;
        self.file.flush().with_context(|| format!("writing {}", self.path.display()))
    }
}

/// Every line of a JSON-lines file as a `T` (blank lines skipped); an error names the file and
/// the line.
pub fn read_json_lines<T: DeserializeOwned>(path: &Path) -> anyhow::Result<Vec<T>> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    text.lines()
        .enumerate()
        .filter(|(_, line)| !line.trim().is_empty())
        .map(|(i, line)| {
            serde_json::from_str(line).with_context(|| format!("{} line {}", path.display(), i + 1))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn appends_one_line_per_value() {
        let directory = std::env::temp_dir().join(format!("runlog-{}", std::process::id()));
        std::fs::create_dir_all(&directory).unwrap();
        let path = directory.join("log.jsonl");
        let _ = std::fs::remove_file(&path);
        JsonLines::append(&path).unwrap().write(&serde_json::json!({"a": 1})).unwrap();
        let mut again = JsonLines::append(&path).unwrap();
        again.write(&[1, 2]).unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "{\"a\":1}\n[1,2]\n");
        std::fs::remove_dir_all(&directory).unwrap();
    }

    #[test]
    fn the_reader_names_the_line_it_cannot_parse() {
        let directory = std::env::temp_dir().join(format!("runlog-read-{}", std::process::id()));
        std::fs::create_dir_all(&directory).unwrap();
        let path = directory.join("log.jsonl");
        std::fs::write(&path, "1\n\n2\n").unwrap();
        assert_eq!(read_json_lines::<u32>(&path).unwrap(), vec![1, 2]);
        std::fs::write(&path, "1\n2\n{\n").unwrap();
        let error = format!("{:#}", read_json_lines::<u32>(&path).unwrap_err());
        assert!(error.contains("log.jsonl line 3"), "{error}");
        std::fs::remove_dir_all(&directory).unwrap();
    }
}
