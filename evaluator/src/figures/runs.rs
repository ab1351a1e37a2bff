//! Reading what the training figures show: a run's `train.jsonl` and the rules of its matches.

use std::path::Path;
use tennis_runlog::{read_json_lines, MatchRecord, MatchRules, RunDirectory};
use tennis_sim::BestOf;

/// One run's training log, named for the legend.
#[derive(Clone, Debug)]
pub struct TrainingRun {
    pub name: String,
    pub records: Vec<MatchRecord>,
    pub best_of: BestOf,
}

impl TrainingRun {
    /// Reads a run's `train.jsonl`; the run is named by its directory and played best of the sets
    /// its `config.json` says (three if there is none).
    pub fn read(path: &Path) -> anyhow::Result<TrainingRun> {
        let records: Vec<MatchRecord> = read_json_lines(path)?;
        anyhow::ensure!(!records.is_empty(), "{} has no matches", path.display());
        let run = RunDirectory::new(path.parent().unwrap_or(Path::new(".")));
        Ok(TrainingRun { name: run.name(), records, best_of: run_best_of(&run) })
    }
}

/// The sets a run's matches were played best of, as its `config.json` says (three if there is
/// none).
pub fn run_best_of(run: &RunDirectory) -> BestOf {
    std::fs::read_to_string(run.config())
        .ok()
        .and_then(|text| serde_json::from_str::<MatchRules>(&text).ok())
        .map_or(BestOf::Three, |rules| rules.best_of)
}
