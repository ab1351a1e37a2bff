//! tennis-runlog: a run's directory and the files in it, shared by the learner and the evaluator.
//!
//! - `run_directory`: `RunDirectory`, the one place that names every file of a run;
//! - `records`: the schemas shared by a file's writer and its readers (`MatchRecord`, the match
//!   rules of `config.json`, a checkpoint's progress);
//! - `json_lines`: the JSON-lines appender and the one reader, with line-numbered errors;
//! - `tensorboard`: TensorBoard event files.

pub mod json_lines;
pub mod records;
pub mod run_directory;
pub mod tensorboard;

pub use json_lines::{read_json_lines, JsonLines};
pub use records::{CheckpointProgress, MatchRecord, MatchRules};
pub use run_directory::RunDirectory;
pub use tensorboard::EventWriter;
