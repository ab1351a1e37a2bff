//! tennis-learner: the replay buffer, the schedules (curriculum, epsilon, target sync), run files
//! and checkpoints, and the paper's training loop (`local` mode, one process).

pub mod config;
pub mod learning;
pub mod local;
pub mod replay;
pub mod run_files;
pub mod schedule;
pub mod tensorboard;

pub use config::TrainConfig;
pub use learning::{Learner, Progress};
pub use local::{train, LocalTrainer};
pub use replay::{ReplayBuffer, Transition};
pub use run_files::{MatchRecord, RunFiles};
pub use schedule::{Curriculum, EpsilonSchedule};
