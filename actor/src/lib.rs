//! tennis-actor: plays matches for the learner. `lockstep` is the acting itself (V matches side
//! by side, one batched forward pass per step), which `local` training runs in process too;
//! `weights` takes the learner's snapshots; `service` joins them to the learner over Zenoh, with
//! `outbox` keeping what the learner has not acknowledged yet.

pub mod lockstep;
pub mod outbox;
pub mod service;
pub mod weights;

pub use lockstep::{FinishedMatch, Lockstep, PlaySchedule, MAX_LOCKSTEP};
pub use service::{ActorOptions, ActorReport, ActorService};
pub use weights::{network_from_snapshot, WeightClient};
