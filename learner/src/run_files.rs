//! What the learner writes into its run directory (`tennis_runlog::RunDirectory` names every
//! file): `config.json`, a `train.jsonl` line and TensorBoard scalars per match; checkpoints are
//! the learner's own (`learning`).

use crate::config::TrainConfig;
use anyhow::Context;
use std::fs::File;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use tennis_runlog::{EventWriter, JsonLines, MatchRecord, RunDirectory};

pub struct RunFiles {
    directory: RunDirectory,
    train_log: JsonLines,
    events: EventWriter,
}

impl RunFiles {
    /// A new run's directory, which must not hold a run yet; writes `config.json`.
    pub fn create(directory: &Path, config: &TrainConfig) -> anyhow::Result<RunFiles> {
        let run = RunDirectory::new(directory);
        if run.train_log().exists() {
            anyhow::bail!(
                "{} already holds a run: choose another --run-id or pass --resume",
                directory.display()
            );
        }
        std::fs::create_dir_all(directory)
            .with_context(|| format!("creating {}", directory.display()))?;
        std::fs::write(run.config(), serde_json::to_vec_pretty(config)?)?;
        RunFiles::open(run)
    }

    /// A resumed run's directory: its training log keeps its first `matches_done` lines and
    /// drops any later ones (played after the checkpoint it resumes from).
    pub fn reopen(directory: &Path, matches_done: u64) -> anyhow::Result<RunFiles> {
        let run = RunDirectory::new(directory);
        let log_path = run.train_log();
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
        RunFiles::open(run)
    }

    fn open(directory: RunDirectory) -> anyhow::Result<RunFiles> {
        let train_log = JsonLines::append(&directory.train_log())?;
        let events = EventWriter::create(&directory.tensorboard(), "tennis-learner")?;
        Ok(RunFiles { directory, train_log, events })
    }

    pub fn directory(&self) -> &Path {
        self.directory.root()
    }

    pub fn checkpoint_directory(&self, matches: u64) -> PathBuf {
        self.directory.checkpoint(matches)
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
