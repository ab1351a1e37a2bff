//! tennis-runlog: the files a run is logged to, shared by the learner and the evaluator: JSON-lines
//! appenders (`train.jsonl`, `eval.jsonl`, a sweep's `--json`) and TensorBoard event files.

pub mod json_lines;
pub mod tensorboard;

pub use json_lines::JsonLines;
pub use tensorboard::EventWriter;
