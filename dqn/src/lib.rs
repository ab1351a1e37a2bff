//! tennis-dqn: the paper's Q-networks on libtorch (tch), action selection over the phase's valid
//! actions, the DDQN update and its ablations, weight snapshots and checkpoint files. No Zenoh.
//!
//! A guided tour, leaves first:
//! - `cpu`: the CPU's view of tensor buffers (slices, CPU floats, the subnormal flush);
//! - `network`: `Architecture`, its `Shape` at a width, their named parameter layout and
//!   `QNetwork` (one flat buffer, a forward pass on any device, under autograd too);
//! - `select`: greedy and epsilon-greedy actions over the valid ones, batched;
//! - `player`: a network in the playing mode: the opponent's seat, its exact standing;
//! - `config` and `batch`: what an update is configured by and the batches it takes;
//! - `adam`: Adam and the gradient-norm clip, on tensors and on CPU buffers;
//! - `kernels`: the fast CPU route, the one hand-written backward pass;
//! - `update`: `Trainer`, the update itself, by autograd (any device) or the kernels route;
//! - `ensemble`: several networks playing as one, written as one wider network;
//! - `snapshot`: a network as a weight snapshot carries it, and back;
//! - `tabular`: the tabular learner trained beside a network on the same batches;
//! - `checkpoint`: checkpoint directories.

pub mod adam;
pub mod batch;
pub mod checkpoint;
pub mod config;
mod cpu;
pub mod ensemble;
mod kernels;
pub mod network;
pub mod player;
pub mod select;
pub mod snapshot;
pub mod tabular;
pub mod update;

pub use batch::{Batch, CpuBatch};
pub use config::{AdvantageGap, Algorithm, Inputs, NextActions, OutputInit, UpdateConfig};
pub use cpu::{cpu_floats, flush_denormals_on_this_thread};
pub use ensemble::{compose, compose_into, composed_shape};
pub use kernels::q_values;
pub use network::{Architecture, QNetwork, Shape, PAPER_HIDDEN_UNITS};
pub use player::{
    playing_table, point_game_actions, ExploringOpponent, GreedyChoices, NetworkOpponent,
};
pub use select::{epsilon_greedy_rows, play_greedy_lockstep};
pub use snapshot::{named_tensors, network_from_snapshot};
pub use tabular::TabularQ;
pub use update::{Compute, Trainer, UpdateRoute, UpdateStats};
