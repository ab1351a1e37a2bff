//! tennis-learner: the replay buffer, the schedules (curriculum, epsilon, target sync), the rate
//! limiter, run files and checkpoints, and the training loop in both modes: `local` (the paper's
//! loop in one process) and `run` (the service that actors feed over Zenoh).

pub mod config;
pub mod learning;
pub mod local;
pub mod rate_limiter;
pub mod replay;
pub mod run_files;
pub mod schedule;
pub mod service;
pub mod snapshot;
pub mod tensorboard;

pub use config::TrainConfig;
pub use learning::{Learner, Progress};
pub use local::{train, LocalTrainer};
pub use rate_limiter::RateLimiter;
pub use replay::{ReplayBuffer, Transition};
pub use run_files::{MatchRecord, RunFiles};
pub use schedule::{Curriculum, EpsilonSchedule};
pub use service::{batch_transitions, LearnerService, ServiceOptions, ServiceReport};
pub use snapshot::weight_snapshot;
