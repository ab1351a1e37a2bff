//! tennis-process: what every tennis-rl binary shares besides its Zenoh session (that is
//! `tennis-transport`'s), so that the offline commands need no Zenoh.
//!
//! - `cli`: the parsers of ids, skills and match lengths, and exit code 2 for bad input;
//! - `logs`: the logs on standard error;
//! - `shutdown`: the shutdown request a signal makes.

pub mod cli;
pub mod logs;
pub mod shutdown;

pub use cli::{exit_bad_input, parse_best_of, parse_id, parse_skill};
pub use logs::{init_logs, init_logs_filtered};
pub use shutdown::Shutdown;
