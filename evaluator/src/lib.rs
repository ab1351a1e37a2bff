//! tennis-evaluator: measures policies the way the paper does (match win rate with confidence
//! intervals, returns, serve and return efficiency, action usage by phase) over a sweep of
//! opponent skills, with the random baseline and the exact optimum beside every result; and
//! follows a distributed run's weight snapshots (`watch`), writing its dashboard logs.
//!
//! A guided tour: `metrics` (rates with 95% intervals, regret and strategy cells); `sweep` (a
//! policy over skills, the baselines beside it); `trained` (a checkpoint as a policy); `report`
//! (tables); `standing` (exact standings against playing opponents: best response,
//! exploitability, styles); `figures` (the paper's figures and the strategy map); `eval_log`
//! (`eval.jsonl`); `end_of_run` (whether a run's final weights play below its second half's best);
//! `judge` (a checkpoint against a protocol's targets, paired with the game's
//! optimum on the same matches, and the protocol's table);
//! `run_report` (a run's report page); `watch` (following a run over Zenoh, the only module that
//! opens a session); `advisor` and `demo` (asking a policy about situations; the predictor itself is
//! `tennis_solve::predictor`).

pub mod advisor;
pub mod demo;
pub mod end_of_run;
pub mod eval_log;
pub mod figures;
pub mod judge;
pub mod metrics;
pub mod report;
pub mod run_report;
pub mod standing;
pub mod sweep;
pub mod trained;
pub mod watch;
