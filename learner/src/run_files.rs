//! A training run's files under `runs/<run-id>/`: `config.json`, `train.jsonl` (one line per
//! match), TensorBoard event files under `tensorboard/`, and checkpoints under `checkpoints/`.

use crate::config::TrainConfig;
use anyhow::Context;
use serde::{Deserialize, Serialize};
use std::fs::File;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use tennis_runlog::{EventWriter, JsonLines};

/// One line of `train.jsonl`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MatchRecord {
    pub r#match: u64,
    pub skill: f64,
    #[serde(rename = "return")]
    pub episode_return: f64,
    pub steps: u32,
    pub won: bool,
    pub truncated: bool,
    pub epsilon: f64,
    /// Mean TD loss over the match's updates (none before training starts).
    pub mean_loss: Option<f64>,
    pub updates: u64,
    pub global_steps: u64,
    pub win_rate_100: f64,
    /// Wall-clock fields: they differ from run to run.
    pub steps_per_second: f64,
    pub wall_seconds: f64,
}

pub struct RunFiles {
    directory: PathBuf,
    train_log: JsonLines,
    events: EventWriter,
}

const CHECKPOINTS: &str = "checkpoints";
const TRAIN_LOG: &str = "train.jsonl";

impl RunFiles {
    /// A new run's directory, which must not hold a run yet; writes `config.json`.
    pub fn create(directory: &Path, config: &TrainConfig) -> anyhow::Result<RunFiles> {
        let log_path = directory.join(TRAIN_LOG);
        if log_path.exists() {
            anyhow::bail!(
                "{} already holds a run: choose another --run-id or pass --resume",
                directory.display()
            );
        }
        std::fs::create_dir_all(directory)
            .with_context(|| format!("creating {}", directory.display()))?;
        std::fs::write(directory.join("config.json"), serde_json::to_vec_pretty(config)?)?;
        RunFiles::open(directory)
    }

    /// A resumed run's directory: its training log keeps its first `matches_done` lines and
    /// drops any later ones (played after the checkpoint it resumes from).
    pub fn reopen(directory: &Path, matches_done: u64) -> anyhow::Result<RunFiles> {
        let log_path = directory.join(TRAIN_LOG);
        let kept: Vec<String> = match File::open(&log_path) {
            Ok(file) => BufReader::new(file)
                .lines()
                .take(matches_done as usize)
                .collect::<Result<_, _>>()?,
            Err(_) => Vec::new(),
        };
        let mut text = kept.join("\n");
        if !text.is_empty() {
            text.push('\n');
        }
        std::fs::write(&log_path, text)?;
        RunFiles::open(directory)
    }

    fn open(directory: &Path) -> anyhow::Result<RunFiles> {
        let train_log = JsonLines::append(&directory.join(TRAIN_LOG))?;
        let events = EventWriter::create(&directory.join("tensorboard"), "tennis-learner")?;
        Ok(RunFiles { directory: directory.to_path_buf(), train_log, events })
    }

    pub fn directory(&self) -> &Path {
        &self.directory
    }

    pub fn checkpoint_directory(&self, matches: u64) -> PathBuf {
        self.directory.join(CHECKPOINTS).join(format!("match-{matches:05}"))
    }

    /// The checkpoint with the most matches, if any.
    pub fn latest_checkpoint(directory: &Path) -> Option<PathBuf> {
        let entries = std::fs::read_dir(directory.join(CHECKPOINTS)).ok()?;
        entries
            .filter_map(Result::ok)
            .filter(|e| e.file_name().to_string_lossy().starts_with("match-"))
            .map(|e| e.path())
            .max()
    }

    pub fn record_match(&mut self, record: &MatchRecord) -> anyhow::Result<()> {
        self.train_log.write(record)?;
        let step = record.global_steps as i64;
        let events = &mut self.events;
        events.scalar("charts/episodic_return", step, record.episode_return)?;
        events.scalar("charts/episodic_length", step, f64::from(record.steps))?;
        events.scalar("charts/win_rate_100", step, record.win_rate_100)?;
        events.scalar("charts/epsilon", step, record.epsilon)?;
        events.scalar("charts/skill", step, record.skill)?;
        events.scalar("charts/SPS", step, record.steps_per_second)?;
        if let Some(loss) = record.mean_loss {
            events.scalar("losses/td_loss", step, loss)?;
        }
        events.flush()?;
        Ok(())
    }
}
