//! tennis-actor: plays matches for the learner.
//!
//! - `lockstep`: the acting itself (V matches side by side, one batched forward pass per step),
//!   which `local` training runs in process too;
//! - `outbox`: what the learner has not acknowledged yet, sent again while acknowledgements stall;
//! - `service`: the actor process, joined to the learner over Zenoh (its weights through
//!   `tennis_transport::WeightClient`).

pub mod lockstep;
pub mod outbox;
pub mod service;

pub use lockstep::{FinishedMatch, Lockstep, PlaySchedule, MAX_LOCKSTEP};
pub use service::{ActorOptions, ActorReport, ActorService};
