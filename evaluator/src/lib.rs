//! tennis-evaluator: measures policies the way the paper does (match win rate with confidence
//! intervals, returns, serve and return efficiency, action usage by phase) over a sweep of
//! opponent skills, with the random baseline and the exact optimum beside every result; and
//! follows a distributed run's weight snapshots (`watch`), writing its dashboard logs.

pub mod advisor;
pub mod demo;
pub mod eval_log;
pub mod figures;
pub mod metrics;
pub mod predict;
pub mod report;
pub mod run_report;
pub mod sweep;
pub mod trained;
pub mod watch;
