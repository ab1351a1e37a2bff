//! tennis-dqn: the paper's Q-networks on libtorch (tch), action selection over the phase's valid
//! actions, the DDQN update and its ablations, and checkpoint files.

pub mod adam;
pub mod checkpoint;
mod host_update;
pub mod network;
pub mod select;
pub mod update;

pub use network::{host_floats, Architecture, QNetwork};
pub use select::{epsilon_greedy_rows, greedy_action, play_greedy_lockstep, ActionMask};
pub use update::{Algorithm, Batch, HostBatch, NextActions, Trainer, UpdateConfig, UpdateStats};
