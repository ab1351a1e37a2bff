//! tennis-actor: plays matches for the learner.
//!
//! - `lockstep`: the acting itself (V matches side by side, one batched forward pass per step),
//!   which `local` training runs in process too;
//! - `flow_lease`: the learner's flow signal as the actor holds it (fresh or stale, its window);
//! - `service`: the actor process, joined to the learner over Zenoh (its weights through
//!   `tennis_transport::WeightClient`, its messages through `tennis_transport::ActorSender`,
//!   which keeps what the learner has not acknowledged yet and sends it again).

pub mod flow_lease;
pub mod lockstep;
pub mod service;

pub use lockstep::{Lockstep, MAX_LOCKSTEP};
pub use service::{ActorOptions, ActorReport, ActorService};
