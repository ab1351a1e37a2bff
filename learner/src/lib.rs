//! tennis-learner: the replay buffer, the schedules (curriculum, epsilon, target sync), the rate
//! limiter, run files and checkpoints, and the training loop in both modes: `local` (the paper's
//! loop in one process) and `run` (the service that actors feed over Zenoh).
//!
//! A guided tour: `config` (every setting and the presets) and `schedule` (curriculum, epsilon);
//! `replay` (the buffer), `priority` (prioritized replay's draw) and `n_step` (n-step returns);
//! `run_files` (what the learner writes into its run directory); `checkpoints` (which
//! checkpoints and training states a run keeps); `networks` (the networks a run
//! trains: the online network, its target and its playing average); `learning` (`Learner`: networks, buffer, schedules, the bookkeeping of a finished match, checkpoints); `league` (its first members and when the
//! online network joins it); `snapshot` (its weights
//! as a message); `local` (the loop in one process); `rate_limiter` and `service` (the learner
//! over Zenoh).

pub mod checkpoints;
pub mod config;
pub mod league;
pub mod learning;
pub mod local;
pub mod n_step;
pub mod networks;
pub mod rate_limiter;
pub mod replay;
pub mod run_files;
pub mod schedule;
pub mod service;
pub mod snapshot;

pub use checkpoints::Keeping;
pub use config::{FinalWeights, Preset, TargetSync, TrainConfig};
pub use learning::{Learner, Progress};
pub use local::LocalRun;
pub use rate_limiter::RateLimiter;
pub use replay::{Horizon, ReplayBuffer};
pub use run_files::RunFiles;
pub use schedule::{Curriculum, EpsilonSchedule, LearningRateDecay};
pub use service::{LearnerService, ServiceOptions, ServiceReport};
pub use snapshot::weight_snapshot;
