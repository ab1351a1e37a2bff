//! tennis-dqn: the paper's dueling Q-network on libtorch (tch). Parameters carry the names an
//! equivalent PyTorch module would give them, so checkpoints load into PyTorch by name.

pub mod network;

pub use network::DuelingQNet;
