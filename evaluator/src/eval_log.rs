//! `eval.jsonl`, the evaluator's log of a run: one `EvalRecord` per snapshot and skill, written by
//! `watch` and read back as the history of snapshots by the reports.

use crate::sweep::SkillResult;
use serde::{Deserialize, Serialize};
use std::path::Path;
use tennis_runlog::read_json_lines;
use tennis_solve::point_game::Standing;

/// One line of `eval.jsonl`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct EvalRecord {
    pub version: u64,
    pub matches_trained: u64,
    pub training_over: bool,
    pub wall_seconds: f64,
    #[serde(flatten)]
    pub result: SkillResult,
    /// For a run against playing opponents: the snapshot's exact standing at this skill
    /// (exploitability, match-win against each style).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub standing: Option<Standing>,
}

/// One evaluated snapshot of the weights.
#[derive(Clone, Debug)]
pub struct Snapshot {
    pub version: u64,
    pub matches_trained: u64,
    pub training_over: bool,
    pub results: Vec<SkillResult>,
    /// Its exact standings against playing opponents, one per skill (a run against them only).
    pub standings: Vec<Standing>,
}

/// The watcher's log as snapshots, in the order they were swept.
pub fn read_eval_log(path: &Path) -> anyhow::Result<Vec<Snapshot>> {
    let mut history: Vec<Snapshot> = Vec::new();
    for record in read_json_lines::<EvalRecord>(path)? {
        match history.last_mut() {
            Some(last) if last.version == record.version => {
                last.results.push(record.result);
                last.standings.extend(record.standing);
            }
            _ => history.push(Snapshot {
                version: record.version,
                matches_trained: record.matches_trained,
                training_over: record.training_over,
                results: vec![record.result],
                standings: record.standing.into_iter().collect(),
            }),
        }
    }
    anyhow::ensure!(!history.is_empty(), "{} holds no evaluations", path.display());
    Ok(history)
}
